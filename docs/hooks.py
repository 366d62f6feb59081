"""MkDocs hooks: the committed figures and the API pages.

- The pages link figures as ``../results/<fig>/<fig>.png``, which is right on GitHub (from
  ``docs/``); the site serves the same files under ``results/`` beside the pages.
- ``api/<room>.md`` is written at build time, one mkdocstrings block per module found in the
  room, so a new or renamed module is documented without editing a page.
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "microbot_rl"
#: Each API page: its title line and the modules it documents (a room: every module in it).
ROOMS = {
    "world": "The world: robot physics (Eq. 6), vessels, red blood cells, scenes, the voxel sensor, the simulator.",
    "nav": "The RL problem and its learner: the goal env, observations, the 3-D CNN features extractor, HER replay, training, policies.",
    "control": "Controllers: the learned policy, Algorithm 1 and the recovery rule, the baselines, flow remapping, rescaling, rollouts.",
    "evaluation": "Metrics and statistics: every number in the tables.",
    "experiments": "One module per figure (case, aggregate, plot), the shared case machinery, the benchmarks, the results page.",
}
BASE = ("errors", "io", "plotting", "provenance")


def _api_page(title: str, intro: str, modules: list[str]) -> str:
    lines = [f"# {title}", "", intro, ""]
    for module in modules:
        lines += [f"::: {module}", ""]
    return "\n".join(lines)


def on_files(files: Files, config) -> Files:
    for png in sorted((ROOT / "results").glob("*/*.png")):
        files.append(File.generated(config, png.relative_to(ROOT).as_posix(), abs_src_path=str(png)))
    for room, intro in ROOMS.items():
        modules = [f"microbot_rl.{room}"]
        modules += [f"microbot_rl.{room}.{p.stem}" for p in sorted((PACKAGE / room).glob("*.py")) if p.stem != "__init__"]
        files.append(File.generated(config, f"api/{room}.md", content=_api_page(f"`microbot_rl.{room}`", intro, modules)))
    base = _api_page("Base modules", "Leaf modules any room may import.", [f"microbot_rl.{m}" for m in BASE])
    files.append(File.generated(config, "api/base.md", content=base))
    return files


def on_page_markdown(markdown: str, page, config, files) -> str:
    depth = page.file.src_uri.count("/")
    return markdown.replace("](../results/", "](" + "../" * depth + "results/")
