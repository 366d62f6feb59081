"""Griffe extension: the package's Sphinx roles as mkdocstrings cross-references.

The docstrings are reST-flavoured (``:param x:`` fields, which mkdocstrings' ``sphinx`` style
parses) and name other objects with Sphinx roles (``:func:`~microbot_rl.evaluation.stats.success_ci```).
mkdocstrings renders Markdown, where such a role would print as it is written; this extension
rewrites each one before rendering: to an autorefs link where the target is an object of the
package (absolute, or relative to the docstring's module or class), to inline code otherwise
(an object of another library). A constant documented the Sphinx way, by ``#:`` comment lines
above it, gets that comment as its docstring.
"""

from __future__ import annotations

import re
from typing import Any

from griffe import AliasResolutionError, CyclicAliasError, Docstring, Extension, GriffeLoader, Object

ROLE = re.compile(r":(?:func|class|mod|data|meth|attr|exc|obj|const):`(~?)([^`]+)`")


class SphinxRoles(Extension):
    """Rewrite ``:role:`target``` in every docstring of the package."""

    def on_object(self, *, obj: Object, loader: GriffeLoader, **kwargs: Any) -> None:
        if obj.is_attribute and obj.docstring is None:
            self._comment_docstring(obj)
        if obj.docstring is None or ":" not in obj.docstring.value:
            return
        obj.docstring.value = ROLE.sub(lambda m: self._reference(m, obj, loader), obj.docstring.value)

    @staticmethod
    def _comment_docstring(obj: Object) -> None:
        """Take the ``#:`` lines right above an attribute as its docstring."""
        try:
            lines = obj.module.lines
        except (AliasResolutionError, CyclicAliasError, ValueError):
            return
        comment, k = [], (obj.lineno or 1) - 2
        while k >= 0 and lines[k].lstrip().startswith("#:"):
            comment.insert(0, lines[k].lstrip()[2:].strip())
            k -= 1
        if comment:
            obj.docstring = Docstring("\n".join(comment), lineno=k + 2, parent=obj)

    @staticmethod
    def _reference(match: re.Match, obj: Object, loader: GriffeLoader) -> str:
        short, target = match.group(1) == "~", match.group(2).strip().removesuffix("()")
        shown = target.rsplit(".", 1)[-1] if short else target
        scopes = [""] + [f"{p.path}." for p in (obj, obj.parent, obj.module) if p is not None]
        for scope in scopes:
            try:
                found = loader.modules_collection[scope + target]
                path = found.final_target.path if found.is_alias else found.path
            except (KeyError, ValueError, AliasResolutionError, CyclicAliasError):
                continue
            if path.startswith("microbot_rl"):
                return f"[`{shown}`][{path}]"
            break
        return f"`{shown}`"
