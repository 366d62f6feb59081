"""``python -m microbot_rl.cli.export_model results/policies/*`` (``make export-policies``):
write ``model.zip`` (the SB3 model file that ``DDPG.load`` / ``TD3.load`` / ``SAC.load`` and the
RL Zoo open) from each policy directory's ``policy.safetensors`` and ``config.yaml``
(:func:`microbot_rl.nav.export.export_model_zip`). ``model.zip`` is a pickle: share the
directory, and write this where it is used (``docs/policy_files.md``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from microbot_rl.nav.export import export_model_zip


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy_dirs", nargs="+", type=Path, help="directories with policy.safetensors and config.yaml")
    parser.add_argument(
        "--out", type=Path, default=None, help="the file to write (one policy directory only; default: its model.zip)"
    )
    args = parser.parse_args(argv)
    if args.out is not None and len(args.policy_dirs) != 1:
        parser.error("--out takes one policy directory")
    for policy_dir in args.policy_dirs:
        out = export_model_zip(policy_dir, args.out)
        print(f"{out} ({out.stat().st_size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
