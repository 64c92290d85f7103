#!/usr/bin/env python3
"""Checks a solitary-wave run (cases/solitary_wave) against the first-order solitary wave.

Reads the `water_level` gauges `eta_x<mm>_m` of OUT/probes.csv (x in mm from the paddle's rest
position) and prints, per gauge, the crest height (a parabola through the three highest
samples), its arrival time, and the shape error: the RMS over the crest +- 2 h of the measured
elevation against H sech^2(k c (t - t_crest)), normalised by H, with t_crest the measured
arrival (so the shape is compared, not the timing). The celerity is the slope of a
least-squares line of arrival time against x over the gauges from --from-m on, against
sqrt(g (h + H)). Optionally writes a PNG of the gauges against the theory (matplotlib).

    python3 docs/scripts/solitary_wave.py OUT [--height 0.04] [--depth 0.2] [--g 9.8]
        [--from-m 1.5] [--png docs/img/solitary_wave.png]

Used by docs/isph.md, "Piston wave maker".
"""
import argparse
import csv
import math
import re


def crest(ts, ys):
    i = max(range(len(ys)), key=lambda k: ys[k])
    if i == 0 or i == len(ys) - 1:
        return ts[i], ys[i]
    (t0, t1, t2), (y0, y1, y2) = ts[i - 1 : i + 2], ys[i - 1 : i + 2]
    den = (t0 - t1) * (t0 - t2) * (t1 - t2)
    a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / den
    b = (t2 * t2 * (y0 - y1) + t1 * t1 * (y2 - y0) + t0 * t0 * (y1 - y2)) / den
    c = y0 - a * t0 * t0 - b * t0
    tc = -b / (2 * a)
    return tc, c + b * tc + a * tc * tc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--height", type=float, default=0.04)
    ap.add_argument("--depth", type=float, default=0.2)
    ap.add_argument("--g", type=float, default=9.8)
    ap.add_argument("--from-m", type=float, default=1.5)
    ap.add_argument("--png", default=None)
    a = ap.parse_args()
    H, h = a.height, a.depth
    k = math.sqrt(3 * H / (4 * h**3))
    c = math.sqrt(a.g * (h + H))
    with open(f"{a.out}/probes.csv") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    gauges = sorted(
        (int(m.group(1)) / 1000.0, name)
        for name in rows[0]
        if (m := re.fullmatch(r"eta_x(\d+)_m", name))
    )
    print(f"theory: H = {H} m, h = {h} m, c = {c:.4f} m/s, k = {k:.4f} 1/m")
    print("| gauge x (m) | x/h | crest (m) | crest/H | arrival (s) | shape RMS/H |")
    print("|---|---|---|---|---|---|")
    arrivals, curves = [], []
    for x, name in gauges:
        eta = [float(r[name]) - h for r in rows]
        tc, ec = crest(t, eta)
        window = [(ti, ei) for ti, ei in zip(t, eta) if abs(c * (ti - tc)) <= 2 * h]
        rms = math.sqrt(
            sum((ei - H / math.cosh(k * c * (ti - tc)) ** 2) ** 2 for ti, ei in window)
            / len(window)
        )
        print(f"| {x:.2f} | {x / h:.1f} | {ec:.5f} | {ec / H:.3f} | {tc:.4f} | {rms / H:.3f} |")
        if x >= a.from_m:
            arrivals.append((x, tc))
        curves.append((x, tc, eta))
    if len(arrivals) >= 2:
        n = len(arrivals)
        mx = sum(x for x, _ in arrivals) / n
        mt = sum(tc for _, tc in arrivals) / n
        slope = sum((x - mx) * (tc - mt) for x, tc in arrivals) / sum(
            (x - mx) ** 2 for x, _ in arrivals
        )
        cel = 1 / slope
        print(f"celerity over x >= {a.from_m} m: {cel:.4f} m/s, theory {c:.4f} m/s "
              f"({100 * (cel / c - 1):+.2f} %)")
    if a.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4))
        for x, tc, eta in curves:
            (line,) = ax.plot(t, [e / H for e in eta], label=f"x = {x:.1f} m ({x / h:g} h)")
            ax.plot(
                t,
                [1 / math.cosh(k * c * (ti - tc)) ** 2 for ti in t],
                "--",
                color=line.get_color(),
                lw=0.8,
            )
        ax.set_xlabel("t (s)")
        ax.set_ylabel("eta / H")
        ax.set_title(f"solitary wave H/h = {H / h:.2f}: gauges (solid), sech² at the crest (dashed)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(a.png, dpi=120)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
