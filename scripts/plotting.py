"""Helpers shared by the plot scripts: a headless matplotlib, greenbody's
CSV files (comment lines start with '#'), and atomic figure output."""
import argparse
import csv
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported for the scripts)


def run_dir_arguments(doc, default_figure):
    """RUN_DIR [--out FIGURE]; returns (run_dir, figure path)."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out")
    args = ap.parse_args()
    return args.run, args.out or os.path.join(args.run, default_figure)


def rows_by(path, key):
    """The rows of a greenbody CSV grouped by the value of column `key`, in file order."""
    groups = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            groups.setdefault(r[key], []).append(r)
    return groups


def save_figure(fig, out, dpi=110):
    """Writes beside the target, then renames: a crash never leaves half a PNG."""
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(os.path.abspath(out)))
    os.close(fd)
    fig.savefig(tmp, dpi=dpi)
    os.replace(tmp, out)
