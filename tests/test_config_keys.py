"""Every config key an error in world/ or nav/ names is a real key of the composed configs.

An AST scan collects the literal field of every ``check_range``, ``check_int`` and
``ConfigError`` call; a call with ``argument=True`` names a function argument instead and raises
a plain ``ValueError``, so it is skipped.
"""

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from tests.test_training import CONF

PACKAGE = Path(__file__).resolve().parents[1] / "microbot_rl"
ROOMS = ("world", "nav")
CHECKS = {"check_range", "check_int", "ConfigError"}

#: Keys that are deliberately not in any config, with the reason.
API_ONLY: dict[str, str] = {}

#: Files whose fields are built at run time, with the reason.
DYNAMIC: dict[str, str] = {
    "nav/config_checks.py": "fields are the keys of its tables (tests/test_config_checks.py)",
    "nav/devices.py": "check_device(field, value): each caller names its own device key",
    "world/flow.py": "_per_node(key, value, n): each caller names its own world.flow key",
}

_INDEX = re.compile(r"\[(\d+|\{\})\]")


def _field(call: ast.Call) -> ast.expr | None:
    if call.args:
        return call.args[0]
    return next((k.value for k in call.keywords if k.arg == "field"), None)


def literal_keys(source: str) -> Iterator[tuple[int, str | None]]:
    """``(line, key)`` of every check in ``source``; ``key`` is None where it is not literal.
    List indices (``flow[0]``, ``flow[{i}]``) are dropped."""
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        name = getattr(node.func, "id", getattr(node.func, "attr", None))
        if name not in CHECKS:
            continue
        if any(k.arg == "argument" and getattr(k.value, "value", False) for k in node.keywords):
            continue
        arg = _field(node)
        text = None
        if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
            text = arg.value
        elif isinstance(arg, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in arg.values)
        key = None if text is None else _INDEX.sub("", text)
        yield node.lineno, None if key is None or "{}" in key else key


def config_keys(node: object, prefix: str = "") -> Iterator[str]:
    """Every dotted key of a plain config container, list indices dropped."""
    if isinstance(node, dict):
        for k, v in node.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            yield key
            yield from config_keys(v, key)
    elif isinstance(node, list):
        for v in node:
            yield from config_keys(v, prefix)


def unknown_keys(files: dict[str, str], known: set[str]) -> list[str]:
    """``path:line key`` for every checked key of ``files`` (path -> source) that ``known``
    lacks, and every non-literal key outside :data:`DYNAMIC`."""
    bad = []
    for path, source in files.items():
        for line, key in literal_keys(source):
            if key is None and path not in DYNAMIC:
                bad.append(f"{path}:{line} (not a literal key)")
            elif key is not None and key not in known and key not in API_ONLY:
                bad.append(f"{path}:{line} {key}")
    return bad


@pytest.fixture(scope="module")
def known() -> set[str]:
    GlobalHydra.instance().clear()
    keys: set[str] = set()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfgs = [compose("train", overrides=["experiment=vessels"])]
        cfgs += [compose("make_scene", overrides=[f"world={w}"]) for w in ("straight", "curved", "free", "network")]
    for cfg in cfgs:
        keys |= set(config_keys(OmegaConf.to_container(cfg, resolve=False)))
    return keys


def sources() -> dict[str, str]:
    return {str(p.relative_to(PACKAGE)): p.read_text() for room in ROOMS for p in sorted((PACKAGE / room).rglob("*.py"))}


def test_every_key_an_error_names_is_in_a_config(known):
    files = sources()
    found = [k for src in files.values() for _, k in literal_keys(src) if k]
    assert len(found) > 40  # the scan sees the checks at all
    assert unknown_keys(files, known) == []


def test_the_scan_catches_a_wrong_key(known):
    src = (
        'check_range("physics.v_sp", v, 0.0)\n'
        'check_int(f"physics.flow[{i}]", v)\n'
        'raise ConfigError("task.arrival_threshold", v, "> 0")\n'
        'check_int("n_robots", n, 1, argument=True)\n'
        'errors.check_range(f"{prefix}.gamma", g)\n'
    )
    assert unknown_keys({"nav/fake.py": src}, known) == [
        "nav/fake.py:3 task.arrival_threshold",
        "nav/fake.py:5 (not a literal key)",
    ]


def test_the_allow_lists_are_not_stale(known):
    assert not set(API_ONLY) & known
    assert all((PACKAGE / path).is_file() for path in DYNAMIC)
