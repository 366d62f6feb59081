"""Old module paths (before the package was split into rooms) keep importing, with a warning.

``import microbot_rl.robot`` yields the module :mod:`microbot_rl.world.robot` itself (the same
object, so ``isinstance`` and pickles agree), and ``python -m microbot_rl.train`` runs
:mod:`microbot_rl.cli.train`. One table, :data:`MOVED`, lists every move.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: old module path -> new module path. (``microbot_rl.make_scene``, the old map CLI, is not
#: aliased: importing it would replace the public function ``microbot_rl.make_scene``; use
#: ``microbot-make-scene``.)
MOVED: dict[str, str] = {
    "microbot_rl.robot": "microbot_rl.world.robot",
    "microbot_rl.vessel": "microbot_rl.world.vessel",
    "microbot_rl.rbc": "microbot_rl.world.rbc",
    "microbot_rl.rbc_placement": "microbot_rl.world.rbc_placement",
    "microbot_rl.scene": "microbot_rl.world.scene",
    "microbot_rl.voxel_sensor": "microbot_rl.world.voxel_sensor",
    "microbot_rl.simulator": "microbot_rl.world.simulator",
    "microbot_rl.controllers": "microbot_rl.control",
    "microbot_rl.hierarchy": "microbot_rl.control",
    "microbot_rl.rollout": "microbot_rl.control.rollout",
    "microbot_rl.control.paths": "microbot_rl.world.paths",
    "microbot_rl.metrics": "microbot_rl.evaluation.metrics",
    "microbot_rl.nav.evaluate": "microbot_rl.evaluation.lowlevel",
    "microbot_rl.plots": "microbot_rl.plotting",
    "microbot_rl.experiments.common": "microbot_rl.experiments.cases",
    "microbot_rl.train": "microbot_rl.cli.train",
    "microbot_rl.reproduce": "microbot_rl.cli.reproduce",
    "microbot_rl.eval_lowlevel": "microbot_rl.cli.eval_lowlevel",
    "microbot_rl.bench": "microbot_rl.cli.bench",
    "microbot_rl.bench_training": "microbot_rl.cli.bench_training",
}


class _Alias(importlib.abc.Loader):
    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec):
        return importlib.import_module(self.new)

    def exec_module(self, module) -> None:
        pass

    def get_code(self, fullname: str):
        # ``python -m <old path>`` (runpy) runs the new module's code as __main__.
        return importlib.util.find_spec(self.new).loader.get_code(self.new)


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        warnings.warn(f"{fullname} moved to {new}", DeprecationWarning, stacklevel=2)
        spec = importlib.util.find_spec(new)
        alias = importlib.util.spec_from_loader(fullname, _Alias(new), origin=spec.origin)
        alias.has_location = True  # runpy sets __file__ from origin (Hydra finds conf/ by it)
        return alias


def install() -> None:
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
