"""Summarise a cooperation sweep's results.csv into the tables of docs/RESULTS.md.

python tools/cooperation_table.py results/cooperation/results.csv
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from statistics import mean


def main(path: str) -> None:
    cells = defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["strategy"], row["merge_guard"], int(row["robots"]), float(row["ap"]))
            cells[key].append(row)
    print(
        "| strategy | guard | robots | AP | steps (mean) | first merge | merges accepted | "
        "precision | runs with a wrong final map | merges undone |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for (strategy, guard, robots, ap), rows in sorted(cells.items()):
        accepted = sum(int(r["merge_count"]) for r in rows)
        wrong = sum(int(r["wrong_merges"]) for r in rows)
        firsts = [int(r["first_merge_step"]) for r in rows if r["first_merge_step"]]
        undone = sum(int(r["undone_merges"]) for r in rows)
        bad = sum(float(r["map_accuracy"]) < 1.0 for r in rows)
        precision = f"{(accepted - wrong) / accepted:.3f}" if accepted else "-"
        first = f"{mean(firsts):.1f}" if firsts else "-"
        print(
            f"| {strategy} | {'on' if guard == 'True' else 'off'} | {robots} | {ap:g} | "
            f"{mean(int(r['steps']) for r in rows):.1f} | {first} | {accepted} | {precision} | "
            f"{bad} of {len(rows)} | {undone} |"
        )


if __name__ == "__main__":
    main(sys.argv[1])
