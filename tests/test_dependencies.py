"""The locks agree with pyproject.toml's ranges and with each other, and ``make install`` made
this environment from ``requirements.lock``.

``make lock`` writes ``requirements.lock`` (``make install``), ``requirements-cluster.lock``
(``make test-cluster``) and ``requirements-zoo.lock`` (the RL Zoo); these checks catch a hand
edit, a range changed without ``make lock``, and an environment that no longer matches the lock.
"""

from __future__ import annotations

import tomllib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

from tests.helpers import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
EXTRAS = {"main": ("dev",), "cluster": ("dev", "cluster"), "zoo": ("dev", "zoo")}
LOCKS = {name: ROOT / ("requirements.lock" if name == "main" else f"requirements-{name}.lock") for name in EXTRAS}
TORCH = "2.13.0"  # the shipped policies' torch: pinned in both locks


def read_lock(path: Path) -> dict[str, Version]:
    """``{name: version}`` of a lock, which must hold exact pins only (no URL, path or marker)."""
    pins = {}
    for line in path.read_text().splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            req = Requirement(line)
            (spec,) = req.specifier
            assert spec.operator == "==" and not req.url and req.marker is None, line
            pins[canonicalize_name(req.name)] = Version(spec.version)
    return pins


def requirements(extras: tuple[str, ...]) -> list[Requirement]:
    """pyproject.toml's dependencies with ``extras``, and the lock's constraints ([tool.uv])."""
    project = PYPROJECT["project"]
    lines = list(project["dependencies"])
    for extra in extras:
        lines += project["optional-dependencies"][extra]
    lines += PYPROJECT["tool"]["uv"]["constraint-dependencies"]
    return [Requirement(line) for line in lines]


@pytest.mark.parametrize("lock", sorted(LOCKS))
def test_the_lock_pins_every_requirement_within_its_range(lock: str):
    pins = read_lock(LOCKS[lock])
    assert pins["torch"] == Version(TORCH)  # no local label: pip takes any build of it
    for req in requirements(EXTRAS[lock]):
        name = canonicalize_name(req.name)
        assert name in pins, f"{req} is not in {LOCKS[lock].name}: run `make lock`"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"{LOCKS[lock].name} pins {name}=={pins[name]} outside {req}: run `make lock`"
        )


@pytest.mark.parametrize("extra", ["cluster", "zoo"])
def test_installing_an_extra_changes_no_version_of_the_main_lock(extra: str):
    main, more = read_lock(LOCKS["main"]), read_lock(LOCKS[extra])
    assert main.items() <= more.items(), {n: (v, more.get(n)) for n, v in main.items() if more.get(n) != v}


def test_this_environment_has_the_locked_versions():
    """What ``make install`` gives; a stale .venv (the lock changed since) fails here."""
    wrong = {}
    for name, pinned in read_lock(LOCKS["main"]).items():
        try:
            installed = Version(version(name))
        except PackageNotFoundError:
            installed = None
        # A local build label (torch's +cpu, +cu128) is the same release.
        if installed is None or Version(installed.public) != pinned:
            wrong[name] = (str(pinned), str(installed))
    assert not wrong, f"(locked, installed): {wrong}; run `make install`"
