#!/usr/bin/env python3
"""Mean fluid x-velocity in thin slices of a band in front of the paper's prism, read from a
fluid VTU snapshot of `coordinator run` (appended raw binary, as written by the coordinator).

Usage: slice_velocity.py OUT_DIR/vtk/fluid_000360.vtu [...]

Band: |y - 0.1| < 0.025 m (the prism's width), z < 0.15 m; slices |x - x_c| < 0.006 m at the
x_c below (the prism spans x in [0.375, 0.425] m, its sampling points are at x = 0.35 m).
Used for docs/paper-reproduction.md, "What is left at d = 5 mm". Needs numpy.
"""
import re
import sys

import numpy as np

SLICES = [0.25, 0.30, 0.325, 0.34, 0.35, 0.36, 0.37]
TYPES = {"Float64": "<f8", "UInt8": "u1", "Int64": "<i8"}


def read_vtu(path):
    b = open(path, "rb").read()
    i = b.index(b'<AppendedData encoding="raw">')
    j = b.index(b"_", i) + 1
    head = b[:i].decode()
    out = {}
    pat = r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" format="appended" offset="(\d+)"'
    for m in re.finditer(pat, head):
        t, name, nc, off = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        ln = int(np.frombuffer(b[j + off:j + off + 8], "<u8")[0])  # UInt64 header
        a = np.frombuffer(b[j + off + 8:j + off + 8 + ln], TYPES[t])
        out[name] = a.reshape(-1, nc) if nc > 1 else a
    return out


if __name__ == "__main__":
    for path in sys.argv[1:]:
        v = read_vtu(path)
        x, u = v["Points"], v["velocity"]
        band = (v["solid"] == 0) & (abs(x[:, 1] - 0.1) < 0.025) & (x[:, 2] < 0.15)
        cols = []
        for xc in SLICES:
            s = band & (abs(x[:, 0] - xc) < 0.006)
            mean = u[s, 0].mean() if s.any() else float("nan")
            cols.append(f"x={xc:.3f}: {mean:.2f} m/s ({s.sum()} particles)")
        print(path)
        print("  " + "\n  ".join(cols))
