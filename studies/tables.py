"""The stability studies' tables: CSV rows written and read back, and the command-line switch
that redraws a figure from stored tables instead of rerunning its sweep.

    from studies import tables
    tables.write_rows(OUT / "mach.csv", rows)
    rows = tables.read_rows(folder / "mach.csv")                 # every column a float
    rows = tables.read_rows(path, text=("scene",))               # but these, kept as text
"""

import argparse
import csv
import math
import pathlib

from engine.atomic import atomic_path


def write_rows(path, rows):
    """Rows (dicts) as a CSV, their keys in first-seen order as the header; atomically."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(key for row in rows for key in row))
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)


def read_rows(path, text=(), flags=()):
    """A CSV of write_rows as dicts: the `text` columns as strings, the `flags` columns as
    booleans (written True/False), every other column a float (an empty cell: NaN)."""
    def value(key, cell):
        if key in text:
            return cell
        if key in flags:
            return cell == "True"
        return float(cell) if cell else math.nan

    with open(path) as f:
        return [{key: value(key, cell) for key, cell in row.items()} for row in csv.DictReader(f)]


def parse_args(parser: argparse.ArgumentParser, out) -> argparse.Namespace:
    """The command line of a sweep that can also redraw its figure from stored tables: `parser`'s
    arguments plus --plot-only (run nothing) and --data. The folder `out`, where the sweep
    writes its tables and the figure always goes, is made; `args.data` is then where the
    figure's tables are read from: --data with --plot-only, else `out`."""
    parser.add_argument("--plot-only", action="store_true", help="redraw the figure from the CSVs, run nothing")
    parser.add_argument("--data", type=pathlib.Path, default=out,
                        help="with --plot-only: the folder the CSVs are read from (default: results/stability, "
                             "where the sweep writes them; the stored ones: results/reference/stability)")
    args = parser.parse_args()
    if not args.plot_only:
        args.data = out
    pathlib.Path(out).mkdir(parents=True, exist_ok=True)
    return args
