"""``make results``: write ``docs/results.md`` and the README's summary block from the tables.

``--check`` writes nothing and exits 1 if either committed file differs from what it would
write (:mod:`microbot_rl.experiments.results_page`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from microbot_rl.experiments.results_page import readme_summary, results_page, with_summary
from microbot_rl.io import atomic_write
from microbot_rl.provenance import REPO_ROOT


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=REPO_ROOT, help="the checkout: reads results/, writes docs/ and README.md")
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 if a committed file is stale")
    args = ap.parse_args(argv)
    pages = {
        args.root / "docs" / "results.md": results_page(args.root / "results"),
        args.root / "README.md": with_summary((args.root / "README.md").read_text(), readme_summary(args.root / "results")),
    }
    stale = [path for path, text in pages.items() if not path.is_file() or path.read_text() != text]
    if args.check:
        for path in stale:
            print(f"{path} differs from the tables: run `make results`", file=sys.stderr)
        raise SystemExit(1 if stale else 0)
    for path in stale:
        atomic_write(path, lambda tmp, text=pages[path]: tmp.write_text(text))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
