#!/usr/bin/env python3
"""Markdown tables of a backstop-speed study (decm accuracy's speed_error.csv).

    python3 docs/bench/speed_table.py docs/bench/speed_table1.csv

prints two tables: the ensembles (final values as mean +- standard error over the
members, how quasi-static they ran, the cost in steps), and each setting's bias against
the setting it names (`against`) and against the reference, as bias / one member's sd of
the other ensemble, with the part chaos alone leaves (+-). Within: every bias at most
the sd; resolved: some bias above twice its noise.
"""
import csv
import sys


def num(row, key, digits=3):
    v = row.get(key, "")
    if v == "":
        return "–"
    return f"{float(v):.{digits}g}"


def pm(row, key, se_key, digits=3):
    if row.get(key, "") == "":
        return "–"
    return f"{float(row[key]):.{digits}g} ± {num(row, se_key, 2)}"


def main(path):
    rows = list(csv.DictReader(open(path)))
    rows.sort(key=lambda r: -float(r["backstop_speed_m_s"]) + (0.001 if r["setting"] != "reference" else 0))
    print("| setting | speed [m/s] | members | steps | final height [m] | final ANS [m] | final slope [°] "
          "| mode-2 fraction | KE ratio | fluct. KE ratio | I |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['setting']} | {num(r, 'backstop_speed_m_s')} | {r['finished']}/{r['members']} "
              f"| {int(float(r['steps'])):,} | {pm(r, 'final_height_m', 'final_height_se_m', 4)} "
              f"| {pm(r, 'final_ans_m', 'final_ans_se_m')} | {pm(r, 'final_slope_deg', 'final_slope_se_deg')} "
              f"| {pm(r, 'mode2_fraction', 'mode2_fraction_se', 2)} | {num(r, 'ke_ratio', 2)} "
              f"| {num(r, 'fluct_ke_ratio', 2)} | {num(r, 'inertial_number', 2)} |")
    print()
    print("| setting | against | height | ANS | surface | slope [°] | mode-2 fraction | within | resolved "
          "| within the reference |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r["setting"] == "reference" or not r["against"]:
            continue
        cells = []
        for m, suffix in (("height", ""), ("ans", ""), ("profile", ""), ("slope", "_deg"), ("mode2", "")):
            b, sd, nz = (r[f"against_{m}_bias{suffix}"], r[f"against_{m}_sd{suffix}"], r[f"against_{m}_noise{suffix}"])
            cells.append("–" if b == "" else f"{float(b):.2g} ± {float(nz):.2g} / {float(sd):.2g}")
        print(f"| {r['setting']} | {r['against']} | " + " | ".join(cells) +
              f" | {r['against_within']} | {r['against_resolved']} | {r['within_spread']} |")


if __name__ == "__main__":
    main(sys.argv[1])
