#!/usr/bin/env python3
"""The 5.1 resolved-reference tables of docs/paper-reproduction.md ("5.1 — the resolved
reference converged"): per run of `coordinator run cases/paper_prism_resolved/case.toml`, the
x-force on the prism by its two estimators and the contact part.

Usage: resolved_force.py [--end T] RUN_DIR[:swap] [RUN_DIR[:swap] ...]

For `prism_fx_n` (primary), `prism_fx_pair_n` (second estimator) and `prism_fx_contact_n`:
- peak: the largest value at t <= T of the centred 2 ms moving average (the project's filter
  for impact loads), and its time;
- impulse: the integral of the raw series over 0 < t <= T (rectangle rule on the output step).
The second estimator and the contact part are given against the primary. `:swap` reads a run
whose two estimator columns are the other way round (walled-body runs of builds before the
primary became the images' pair form). Default T = 0.3 s. No numpy needed.
"""
import csv
import os
import sys


def series(run, channel):
    rows = list(csv.DictReader(open(os.path.join(run, "probes.csv"))))
    return [float(r["time_s"]) for r in rows], [float(r[channel]) for r in rows]


def peak_and_impulse(t, y, end):
    dt = t[1] - t[0]
    w = max(1, int(round(0.002 / dt)))
    keep = [i for i in range(len(t)) if t[i] <= end + 1e-9]
    best, at = float("-inf"), 0.0
    for i in keep:
        a = max(0, i - w // 2)
        b = min(len(y), a + w)
        m = sum(y[a:b]) / (b - a)
        if m > best:
            best, at = m, t[i]
    impulse = sum(y[i] for i in keep if t[i] > 0.0) * dt
    return best, at, impulse


def main(argv):
    end = 0.3
    if argv[:1] == ["--end"]:
        end, argv = float(argv[1]), argv[2:]
    print(f"| run | primary peak (N) | at (s) | primary impulse 0–{end} s (N s) "
          "| second: peak | second: impulse | contact share of the impulse |")
    print("|---|---|---|---|---|---|---|")
    for spec in argv:
        run, _, flag = spec.partition(":")
        first, second = "prism_fx_n", "prism_fx_pair_n"
        if flag == "swap":
            first, second = second, first
        p = peak_and_impulse(*series(run, first), end)
        q = peak_and_impulse(*series(run, second), end)
        c = peak_and_impulse(*series(run, "prism_fx_contact_n"), end)
        print(f"| {os.path.basename(run.rstrip('/'))} | {p[0]:.2f} | {p[1]:.4f} | {p[2]:.3f} "
              f"| {100 * (q[0] / p[0] - 1):+.1f} % | {100 * (q[2] / p[2] - 1):+.1f} % "
              f"| {100 * c[2] / p[2]:.0f} % |")


if __name__ == "__main__":
    main(sys.argv[1:])
