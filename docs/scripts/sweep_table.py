#!/usr/bin/env python3
"""The 5.2 width-sweep table of docs/paper-reproduction.md from a `coordinator sweep ... --per-value`
output folder: per width D its first loaded time (from the run's forces.csv), peak force per unit
width, that peak relative to D = 0.05 m, time of peak and peak mean sampled u (from sweep.csv).

Usage: sweep_table.py OUT_DIR PARTICLE_DIAMETER_M
"""
import csv
import os
import sys

base, d = sys.argv[1], float(sys.argv[2])
rows = list(csv.DictReader(open(os.path.join(base, "sweep.csv"))))
ref = next(r for r in rows if abs(float(r["value"]) - 0.05) < 1e-12)
ref_peak = float(ref["peak_fx_per_value"])
print("| D (m) | D/d | first force (s) | peak f_x / D (N/m) | relative to D = 0.05 "
      "| time of peak (s) | peak mean sampled u (m/s) |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    D = float(r["value"])
    forces = csv.DictReader(open(os.path.join(base, r["run_dir"], "forces.csv")))
    first = next(float(x["time_s"]) for x in forces
                 if x["member"] == "prism" and float(x["fx_n"]) != 0.0)
    peak = float(r["peak_fx_per_value"])
    rel = "—" if r is ref else "%+.1f %%" % (100 * (peak / ref_peak - 1))
    print("| %g | %g | %.4f | %.1f | %s | %.4f | %.2f |" % (
        D, D / d, first, peak, rel, float(r["time_of_peak_s"]), float(r["peak_mean_vx_m_s"])))
    sys.stderr.write("D = %s: wall %s s\n" % (r["value"], r["wall_time_s"]))
