"""``scripts/merge_sweeps.py``: the best of several searches of one sweep, per case.

    python scripts/merge_sweeps.py OUT SWEEP_DIR [SWEEP_DIR ...] [--verified] [--force]

See :mod:`armswing.sweep.merge`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from armswing.cli_common import guarded
from armswing.io import FolderExistsError
from armswing.sweep.errors import SweepError
from armswing.sweep.merge import merge
from armswing.sweep.summary import load_summary

PROG = "merge_sweeps"
DESCRIPTION = "The best of several searches of one sweep, per case."


@guarded(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``scripts/merge_sweeps.py``; returns the exit code."""
    ap = argparse.ArgumentParser(prog=PROG, description=DESCRIPTION)
    ap.add_argument("out", type=Path, help="folder to write")
    ap.add_argument("folders", type=Path, nargs="+", help="sweep folders of the same cases")
    ap.add_argument("--force", action="store_true", help="replace an existing OUT")
    ap.add_argument(
        "--verified",
        action="store_true",
        help="prefer gaits whose verify.json passes every check but the return map",
    )
    args = ap.parse_args(argv)
    try:
        out = merge(args.out, args.folders, args.force, args.verified)
    except FolderExistsError as err:
        print(f"merge_sweeps: error: {err.folder} exists; --force replaces it", file=sys.stderr)
        return 2
    except SweepError as err:
        print(f"merge_sweeps: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        reason = err.strerror or err
        print(f"merge_sweeps: error: cannot write {args.out}: {reason}", file=sys.stderr)
        return 2
    summary = load_summary(out)
    picked = {}
    for row in summary["cases"]:
        picked[row["search"]] = picked.get(row["search"], 0) + 1
    counts = ", ".join(f"{n} from {name}" for name, n in picked.items())
    print(f"wrote {out}: {summary['counts']['cases']} cases ({counts})")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
