#!/usr/bin/env python3
"""Checks that regenerated grid references (scripts/grid_reference.py) match the committed ones.

    python3 scripts/compare_grid_references.py reference_data/grid/tubes_400 target/ci-grid/tubes_400

Every CSV file of the committed folder must be in the fresh one with the same header and rows,
each number within 1e-9 relative (1e-12 absolute) of the committed one; the provenance's
Clawpack and solver versions must match. Exits 1 with one line per difference.
"""

import csv
import json
import math
import pathlib
import sys

RELATIVE = 1e-9
ABSOLUTE = 1e-12
SAME_PROVENANCE = ["clawpack", "riemann_solver_sha256_16"]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    committed, fresh = map(pathlib.Path, sys.argv[1:])
    problems = []
    for path in sorted(committed.glob("*.csv")):
        other = fresh / path.name
        if not other.exists():
            problems.append(f"{other} is missing")
            continue
        a, b = rows(path), rows(other)
        if a[0] != b[0] or len(a) != len(b):
            problems.append(f"{path.name}: header or row count differs")
            continue
        for k, (x, y) in enumerate(zip(a[1:], b[1:]), start=2):
            for name, u, v in zip(a[0], x, y):
                u, v = float(u), float(v)
                if not math.isclose(u, v, rel_tol=RELATIVE, abs_tol=ABSOLUTE):
                    problems.append(f"{path.name} row {k} {name}: committed {u!r}, fresh {v!r}")
    p, q = (json.loads((d / "provenance.json").read_text()) for d in (committed, fresh))
    for key in SAME_PROVENANCE:
        if p.get(key) != q.get(key):
            problems.append(f"provenance {key}: committed {p.get(key)!r}, fresh {q.get(key)!r}")
    if problems:
        print("\n".join(problems[:50]))
        sys.exit(1)
    print(f"{fresh} matches {committed}")


if __name__ == "__main__":
    main()
