"""``python -m microbot_rl.cli.export_model results/policies/*``: write ``model.zip`` (the SB3
model file that ``DDPG.load`` / ``TD3.load`` / ``SAC.load`` open) beside each policy
directory's ``policy.pt`` (:func:`microbot_rl.nav.export.export_model_zip`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from microbot_rl.nav.export import export_model_zip


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy_dirs", nargs="+", type=Path, help="directories with policy.pt")
    for policy_dir in parser.parse_args(argv).policy_dirs:
        out = export_model_zip(policy_dir)
        print(f"{out} ({out.stat().st_size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
