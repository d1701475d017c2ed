"""The engine's mode classifier against the labels by eye (README.md).

    python3 docs/labels/compare.py RUNS_DIR [--markdown] [--labels modes_heldout.csv]

RUNS_DIR holds the runs of modes.csv (`decm validate --full --seeds 4 --out RUNS_DIR`).
For each labelled stage it takes the `mode` of the metrics.csv row at the stage's
convergence (the classifier's call for the measure interval ending there: 1 frontal,
2 underthrusting, 0 undetermined) and prints the confusion matrix, labels as rows.
"""
import csv
import os
import sys


def classifier_mode(runs_dir, run, convergence_m):
    with open(os.path.join(runs_dir, run, "metrics.csv")) as f:
        rows = list(csv.DictReader(f))
    best = min(rows, key=lambda r: abs(float(r["convergence_m"]) - convergence_m))
    return int(best["mode"])


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    runs_dir, markdown = argv[1], "--markdown" in argv
    labels_file = argv[argv.index("--labels") + 1] if "--labels" in argv else "modes.csv"
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, labels_file)) as f:
        labels = list(csv.DictReader(f))
    names = {"1": "frontal (1)", "2": "underthrusting (2)", "m": "mixed", "0": "none (0)"}
    cols = [1, 2, 0]
    table = {l: {c: 0 for c in cols} for l in names}
    per_run = {}
    for row in labels:
        mode = classifier_mode(runs_dir, row["run"], float(row["convergence_m"]))
        table[row["label"]][mode] += 1
        per_run.setdefault(row["run"], []).append(f'{row["stage"]}:{row["label"]}/{mode}')
    head = "| label by eye | classifier 1 | classifier 2 | classifier 0 | stages |"
    print(head if markdown else head.replace("|", " "))
    if markdown:
        print("|---|---|---|---|---|")
    for l, name in names.items():
        n = sum(table[l].values())
        if n:
            line = f"| {name} | {table[l][1]} | {table[l][2]} | {table[l][0]} | {n} |"
            print(line if markdown else line.replace("|", " "))
    decided = [(r, l) for l in ("1", "2") for r in [table[l]]]
    agree = table["1"][1] + table["2"][2]
    both = sum(table["1"][c] + table["2"][c] for c in cols)
    print(f"\nstages labelled 1 or 2: {both}; the classifier calls {agree} of them the same "
          f"({agree / both:.2f}), {table['1'][2] + table['2'][1]} the other mode, "
          f"{table['1'][0] + table['2'][0]} undetermined")
    for run, calls in per_run.items():
        print(f"{run}: " + " ".join(calls))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
