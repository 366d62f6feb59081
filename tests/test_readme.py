"""The README's Python example runs as written, and its first screen stays one screen."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_readme_python_example_runs_as_written():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has no Python example"
    assert len(blocks[0].strip().splitlines()) <= 8, "the README's snippet is at most 8 lines"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    env, info = namespace["env"], namespace["info"]
    # one whole episode of the shipped policy, in the physics it is evaluated in
    assert env.unwrapped.physics.noise and np.isfinite(info["distance"])
    assert info["is_success"] and info["distance"] < 3.0  # the target reached (inf-norm, a)
    env.close()


def test_the_readme_is_short_and_its_first_screen_holds_what_it_is_how_to_run_it_and_the_results():
    lines = README.read_text().splitlines()
    assert len(lines) <= 250
    first = "\n".join(lines[:30])
    for must in ("![", "make install", "make test", "make paper", "```python", "<!-- results:end -->"):
        assert must in first, f"the README's first 30 lines lack {must!r}"
