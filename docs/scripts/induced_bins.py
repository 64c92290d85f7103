#!/usr/bin/env python3
"""Bin means of the sampled and the reaction-induced velocity of one member (forces.csv).

Prints, per time bin, the means over the rows of `sampled_<c>_m_s`, `induced_<c>_m_s` and
`mean_<c>_m_s` (the velocity the drag law used), optionally as a percentage of a reference
speed. Used by docs/coupling.md, "The reaction-induced velocity".

    python3 docs/scripts/induced_bins.py OUT [--component x] [--bin 0.1] [--speed 0.5]
        [--member NAME] [--at T ...]

--at T prints the row nearest to time T instead of bins.
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--component", default="x")
    ap.add_argument("--bin", type=float, default=0.1)
    ap.add_argument("--speed", type=float, default=None)
    ap.add_argument("--member", default=None)
    ap.add_argument("--at", type=float, nargs="*", default=None)
    a = ap.parse_args()
    with open(f"{a.out}/forces.csv") as f:
        rows = [r for r in csv.DictReader(f) if a.member is None or r["member"] == a.member]
    if not rows:
        sys.exit(f"{a.out}/forces.csv: no rows")
    c = a.component
    cols = [f"sampled_v{c}_m_s", f"induced_v{c}_m_s", f"mean_v{c}_m_s"]
    scale = (lambda v: 100.0 * v / a.speed) if a.speed else (lambda v: v)
    unit = f"% of {a.speed} m/s" if a.speed else "m/s"
    print(f"{'t (s)':>14} " + " ".join(f"{k:>16}" for k in cols) + f"   ({unit})")
    if a.at:
        for t in a.at:
            r = min(rows, key=lambda r: abs(float(r["time_s"]) - t))
            vals = [scale(float(r[k])) for k in cols]
            print(f"{float(r['time_s']):14.4f} " + " ".join(f"{v:16.4f}" for v in vals))
        return
    t_end = max(float(r["time_s"]) for r in rows)
    k = 0
    while k * a.bin < t_end:
        lo, hi = k * a.bin, (k + 1) * a.bin
        sel = [r for r in rows if lo <= float(r["time_s"]) < hi]
        if sel:
            vals = [scale(sum(float(r[x]) for r in sel) / len(sel)) for x in cols]
            print(f"{lo:6.2f}-{hi:6.2f} " + " ".join(f"{v:16.4f}" for v in vals))
        k += 1


if __name__ == "__main__":
    main()
