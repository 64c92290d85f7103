#!/usr/bin/env python3
"""Fluid x-velocity around a towed member, as a fraction of the tow speed, from the fluid VTU
snapshots of a `cases/towed_thin_member` run (docs/coupling.md, the long-tank paragraph).

Usage: tow_band_velocity.py OUT_DIR X0 [U] [STEP ...]

X0: the member's x at t = 0 (m), U: tow speed in -x (m/s, default 0.5), STEPs: snapshot steps
(default 200 400 800 1200 1600; dt = 1 ms). For each snapshot, at offsets dx from the member
(negative: ahead), the mean u_x / U over slices |x - (x_m + dx)| < 6 mm of the band
|y - 0.1| < 12 mm, 0.02 < z < 0.12 m ("band") and of the whole cross-section ("section").
Needs numpy.
"""
import sys

from slice_velocity import read_vtu

OFFSETS = [-0.3, -0.15, -0.1, -0.06, -0.03, -0.01, 0.02, 0.1, 0.3]


def mean_over(u, mask):
    return u[mask, 0].mean() if mask.any() else float("nan")


def main():
    out, x0 = sys.argv[1], float(sys.argv[2])
    tow = float(sys.argv[3]) if len(sys.argv) > 3 else 0.5
    steps = [int(s) for s in sys.argv[4:]] or [200, 400, 800, 1200, 1600]
    print("dx (m):   " + " ".join(f"{dx:+7.3f}" for dx in OFFSETS))
    for step in steps:
        v = read_vtu(f"{out}/vtk/fluid_{step:06d}.vtu")
        x, u = v["Points"], v["velocity"]
        fluid = v["solid"] == 0
        band = fluid & (abs(x[:, 1] - 0.1) < 0.012) & (x[:, 2] > 0.02) & (x[:, 2] < 0.12)
        xm = x0 - tow * step * 1e-3
        rows = {"band": [], "section": []}
        for dx in OFFSETS:
            near = abs(x[:, 0] - (xm + dx)) < 0.006
            rows["band"].append(mean_over(u, band & near) / tow)
            rows["section"].append(mean_over(u, fluid & near) / tow)
        for name, row in rows.items():
            print(f"t={step * 1e-3:.1f} {name:8s}" + " ".join(f"{r:+7.3f}" for r in row))


if __name__ == "__main__":
    main()
