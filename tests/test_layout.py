"""The package layout: one-way imports between rooms, no import cycles, shipped files sound."""

from __future__ import annotations

import ast
import importlib
import json
import re
import subprocess
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import microbot_rl
from tests.helpers import ROOT

PACKAGE = ROOT / "microbot_rl"
#: Rooms in import order: a module may import its own room and lower ones, never a higher one.
ROOMS: dict[str, int] = {"world": 0, "nav": 1, "control": 2, "evaluation": 3, "experiments": 4, "cli": 5}
#: Base modules, importable from every room; they import base modules only.
BASE_ROOM = -1
BASE = {"errors", "io", "locations", "provenance", "plotting"}
#: The package itself (re-exports the world).
EXEMPT = {"microbot_rl"}
#: Top-level entry points (``python -m microbot_rl.view``): thin shims of a cli module.
ENTRY_POINTS = {"view"}


def room_name(room: int) -> str:
    """``"base"`` or the room's package name."""
    return "base" if room == BASE_ROOM else next(k for k, v in ROOMS.items() if v == room)


def module_room(module: str) -> int | None:
    """The room of a ``microbot_rl`` module; ``None`` if it lies in none (e.g. an old path)."""
    parts = module.split(".")
    if parts == ["microbot_rl"]:
        return ROOMS["world"]  # ``import microbot_rl`` pulls in the world it re-exports
    if parts[1] in ROOMS:
        return ROOMS[parts[1]]
    if len(parts) == 2 and parts[1] in ENTRY_POINTS:
        return ROOMS["cli"]
    return BASE_ROOM if len(parts) == 2 and parts[1] in BASE else None


def is_module(name: str) -> bool:
    """Whether ``name`` (dotted, under microbot_rl) is a module or package on disk."""
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def static_imports(source: str, module: str, is_package: bool) -> Iterator[tuple[int, str]]:
    """``(line, module)`` for every ``microbot_rl`` module that ``source`` imports statically:
    ``import``, ``from ... import`` (absolute or relative), at any depth (functions too)."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "microbot_rl":
                    yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                package = module if is_package else module.rpartition(".")[0]
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - (node.level - 1)])
                if node.module:
                    base = f"{base}.{node.module}"
            else:
                base = node.module or ""
            if base.split(".")[0] != "microbot_rl":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield node.lineno, sub if is_module(sub) else base


def import_violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Each import of ``module``'s source that breaks the direction of the rooms."""
    if module in EXEMPT:
        return []
    own = module_room(module)
    if own is None:
        return [f"{module} lies in no room (rooms: {sorted(ROOMS)}; base: {sorted(BASE)})"]
    out = []
    for line, target in static_imports(source, module, is_package):
        room = module_room(target)
        if room is None:
            out.append(f"{module}:{line} imports {target}, which lies in no room (an old path? import the new one)")
        elif (own == BASE_ROOM and room != BASE_ROOM) or room > own:
            out.append(f"{module}:{line} ({room_name(own)}) imports {target} ({room_name(room)}), a higher room")
    return out


def package_modules() -> list[tuple[Path, str, bool]]:
    """``(file, dotted module name, is a package)`` of every module of microbot_rl."""
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        is_package = parts[-1] == "__init__"
        out.append((path, ".".join(parts[:-1] if is_package else parts), is_package))
    return out


def test_rooms_import_only_lower_rooms_and_base_modules():
    modules = package_modules()
    assert len(modules) > 30 and {"microbot_rl.nav.training", "microbot_rl.cli.train"} <= {m for _, m, _ in modules}
    bad = [v for path, module, pkg in modules for v in import_violations(path.read_text(), module, pkg)]
    assert not bad, "imports against the room order:\n" + "\n".join(bad)


def import_graph(modules: list[tuple[Path, str, bool]]) -> dict[str, set[str]]:
    """Module -> the package modules it imports statically (functions too), itself left out."""
    names = {m for _, m, _ in modules}
    return {
        module: {t for _, t in static_imports(path.read_text(), module, pkg) if t in names and t != module}
        for path, module, pkg in modules
    }


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm, iterative):
    each is a set of modules that import each other in a circle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, targets = work[-1]
            target = next(targets, None)
            if target is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        cycles.append(sorted(component))
            elif target not in index:
                index[target] = low[target] = len(index)
                stack.append(target)
                on_stack.add(target)
                work.append((target, iter(sorted(graph.get(target, ())))))
            elif target in on_stack:
                low[node] = min(low[node], index[target])
    return cycles


def test_no_modules_import_each_other_in_a_circle():
    graph = import_graph(package_modules())
    assert graph["microbot_rl.nav.training"] >= {"microbot_rl.nav.config_checks", "microbot_rl.nav.agent"}
    cycles = import_cycles(graph)
    assert not cycles, "modules that import each other in a circle (a shared name belongs in a leaf):\n" + "\n".join(
        " <-> ".join(c) for c in cycles
    )


def test_cycle_finder_finds_every_circle_and_only_those():
    graph = {
        "a": {"b"},
        "b": {"c"},
        "c": {"a", "d"},  # a -> b -> c -> a
        "d": {"e"},
        "e": set(),
        "f": {"g"},
        "g": {"f"},  # f <-> g
        "h": {"a", "e"},  # into a circle, not on one
    }
    assert sorted(import_cycles(graph)) == [["a", "b", "c"], ["f", "g"]]
    assert import_cycles({k: v - {"a", "f"} for k, v in graph.items()}) == []


def test_cycle_finder_sees_a_function_level_import():
    policy = "def export():\n    from microbot_rl.nav.training import build_model\n"
    training = "from microbot_rl.nav.policy import load_policy\n"
    graph = {
        "microbot_rl.nav.policy": {t for _, t in static_imports(policy, "microbot_rl.nav.policy", False)},
        "microbot_rl.nav.training": {t for _, t in static_imports(training, "microbot_rl.nav.training", False)},
    }
    assert import_cycles(graph) == [["microbot_rl.nav.policy", "microbot_rl.nav.training"]]


@pytest.mark.parametrize(
    ("module", "source", "offending"),
    [
        (
            "microbot_rl.nav.fake",
            "def f():\n    from microbot_rl.evaluation.lowlevel import x\n",
            "microbot_rl.evaluation.lowlevel",
        ),
        ("microbot_rl.nav.fake", "from ..evaluation import lowlevel\n", "microbot_rl.evaluation.lowlevel"),
        ("microbot_rl.nav", "from ..control import PathFollower\n", "microbot_rl.control"),
        ("microbot_rl.world.fake", "import microbot_rl.cli.train\n", "microbot_rl.cli.train"),
        ("microbot_rl.io", "from microbot_rl.world import spec\n", "microbot_rl.world.spec"),
        ("microbot_rl.errors", "from microbot_rl import FreeSpace\n", "microbot_rl"),
        ("microbot_rl.control.fake", "from microbot_rl.robot import RobotParams\n", "microbot_rl.robot"),
    ],
)
def test_import_checker_catches_an_upward_import(module: str, source: str, offending: str):
    found = import_violations(source, module, is_package=module == "microbot_rl.nav")
    assert len(found) == 1 and re.search(rf" imports {re.escape(offending)}[ ,]", found[0]), found


@pytest.mark.parametrize(
    ("module", "source"),
    [
        ("microbot_rl.nav.fake", "from microbot_rl.world.spec import WorldSpec\n"),
        ("microbot_rl.nav.fake", "from . import observation\nfrom .. import errors\n"),
        ("microbot_rl.cli.fake", "import microbot_rl.experiments.fig2\nimport numpy\n"),
        ("microbot_rl.plotting", "from microbot_rl.io import atomic_write\n"),
        ("microbot_rl.experiments.fake", "import microbot_rl\n"),
    ],
)
def test_import_checker_passes_a_downward_import(module: str, source: str):
    assert import_violations(source, module) == []


def test_public_names_resolve():
    import gymnasium

    for name in microbot_rl.__all__:
        assert getattr(microbot_rl, name) is not None, name
    for env_id in microbot_rl.ENV_IDS:
        assert gymnasium.spec(env_id).entry_point.startswith("microbot_rl.nav.registration:")


def _control_names() -> list[str]:
    import microbot_rl.control as control

    return sorted(control._WHERE)


@pytest.mark.parametrize("name", _control_names())
def test_control_lazy_name_is_the_object_of_its_submodule(name: str):
    import microbot_rl.control as control

    where = control._WHERE[name]  # a submodule, or a module of an earlier room (the paths)
    module = where if where.startswith("microbot_rl.") else f"microbot_rl.control.{where}"
    sub = importlib.import_module(module)
    assert getattr(control, name) is getattr(sub, name)


def test_control_rollout_is_the_function_even_after_its_submodule_is_imported():
    import microbot_rl.control as control

    module = importlib.import_module("microbot_rl.control.rollout")
    assert control.rollout is module.rollout and callable(control.rollout)


# --- the shipped policies ----------------------------------------------------------------------

POLICIES = sorted(p for p in (ROOT / "results" / "policies").glob("*") if p.is_dir())


def test_every_policy_a_config_names_is_shipped():
    named = {
        m.group(1) for f in (ROOT / "conf").rglob("*.yaml") for m in re.finditer(r"results/policies/(\w+)", f.read_text())
    }
    assert named >= {"freespace", "vessels_finetune", "vessels_robust"}
    assert named <= {p.name for p in POLICIES}
    # the ablation runs keep their provenance and curves, not their weights
    ablation = {
        m.group(1) for f in (ROOT / "conf").rglob("*.yaml") for m in re.finditer(r"results/ablation/(\w+)", f.read_text())
    }
    for name in ablation:
        run = ROOT / "results" / "ablation" / name
        assert all((run / f).is_file() for f in ("config.yaml", "summary.json", "learning_curve.csv")), name


def test_shipped_policies_are_one_weights_format_and_nothing_pickled():
    from microbot_rl.nav.policy import WEIGHTS

    assert {p.name for p in POLICIES} == {
        "freespace",
        "vessels_finetune",
        "vessels_robust",
        "vessels_robust_memory_still",
        "vessels_network",
        "vessels_robust_td3",
        "vessels_robust_sac",
    }
    assert all((p / WEIGHTS).is_file() for p in POLICIES)
    tracked = subprocess.run(
        ["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert not [f for f in tracked if f.endswith((".pt", ".zip", ".pkl", ".pth"))]  # pickles: never shipped


@pytest.mark.parametrize("policy_dir", POLICIES, ids=lambda p: p.name)
def test_shipped_policy_gives_a_finite_deterministic_bounded_action(policy_dir: Path):
    from microbot_rl.evaluation.lowlevel import sample_starts_targets
    from microbot_rl.nav.observation import MotionHistory, build_observation
    from microbot_rl.nav.policy import load_policy
    from microbot_rl.world.rbc import random_axes
    from microbot_rl.world.scene import Scene
    from microbot_rl.world.vessel import FreeSpace

    pol = load_policy(policy_dir)
    assert pol.model.observation_space["voxels"].shape == ((pol.sensor.size**3 + 7) // 8,)
    rng = np.random.default_rng(3000)
    scene = Scene(FreeSpace())
    n = 32
    pos, targets = sample_starts_targets(scene, n, (5.0, 40.0), rng)
    ori = random_axes(rng, n)
    history = None
    if pol.history:  # a policy with motion memory reads its last steps: a few random ones here
        history = MotionHistory(pol.history, pol.physics.step_length)
        history.reset(pos)
        for _ in range(pol.history):
            history.record(pos + rng.normal(scale=0.5, size=pos.shape), rng.uniform(-1, 1, (n, 2)))
    obs = build_observation(pos, ori, pol.sensor.sense(scene.arrays, pos, ori), targets, history)
    action, _ = pol.predict(obs, deterministic=True)
    assert action.shape == (n, 2) and np.isfinite(action).all()
    assert np.abs(action).max() <= 1.0
    np.testing.assert_array_equal(pol.predict(obs, deterministic=True)[0], action)
    assert action.std(axis=0).min() > 1e-3  # the action depends on where the target is


@pytest.mark.parametrize("policy_dir", POLICIES, ids=lambda p: p.name)
def test_shipped_policy_records_its_provenance(policy_dir: Path):
    from microbot_rl.nav.training import SHIPPED_FILES

    missing = [n for n in SHIPPED_FILES if not (policy_dir / n).is_file()]
    assert not missing, f"{policy_dir.name} lacks {missing}"
    command = (policy_dir / "command.txt").read_text().strip()
    summary = json.loads((policy_dir / "summary.json").read_text())
    prov = json.loads((policy_dir / "provenance.json").read_text())
    assert prov["command"] == summary["command"] == command
    assert {"git_commit", "versions", "parent"} <= set(prov)
    assert prov["versions"]["torch"] == summary["torch"]
    if prov["git_commit"] is None:
        assert prov["git_commit_note"]
    parent = prov["parent"]
    if parent is not None:
        assert not Path(parent["path"]).is_absolute()
        if parent["kind"] == "warm_start" and not (ROOT / parent["path"]).exists():
            # a parent that is not in the repository: say how a rerun differs
            assert "rebuild_note" in summary, f"{policy_dir.name}: parent not shipped"


# --- results hold no machine paths -------------------------------------------------------------

TEXT_SUFFIXES = {".csv", ".json", ".yaml", ".yml", ".txt", ".md", ".svg"}
ABSOLUTE = re.compile(r"(^|[^A-Za-z0-9_.~-])/(work|tmp|root|home|Users)/")


def result_files() -> list[Path]:
    """Files under results/ that git would ship (tracked or not ignored); all without git."""
    try:
        listed = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z", "results"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
        ).stdout.split("\0")
        files = [ROOT / f for f in listed if f]
    except (OSError, subprocess.SubprocessError):
        files = list((ROOT / "results").rglob("*"))
    return sorted(f for f in files if f.is_file())


def absolute_paths(text: str) -> list[tuple[int, str]]:
    """``(line, line text)`` of each line that holds an absolute machine path."""
    return [(i, line.strip()) for i, line in enumerate(text.splitlines(), 1) if ABSOLUTE.search(line)]


def test_absolute_path_scan_finds_machine_paths():
    text = "a: results/policies/x\nb: /work/main/results\nc: https://example.org/home/x\n"
    assert absolute_paths(text) == [(2, "b: /work/main/results")]
    assert absolute_paths("cmd init_from=/tmp/p.pt") and absolute_paths("/home/u/x")
    assert not absolute_paths("~/work/x and ./tmp/x and a_/root/x")


def test_results_hold_no_absolute_machine_paths():
    files = [f for f in result_files() if f.suffix in TEXT_SUFFIXES]
    assert any(f.name == "config.yaml" for f in files)
    found = [
        f"{f.relative_to(ROOT)}:{i}: {line[:160]}" for f in files for i, line in absolute_paths(f.read_text(errors="replace"))
    ]
    assert not found, "absolute machine paths in results/:\n" + "\n".join(found)
