#!/usr/bin/env python3
"""The checkpoint cost table of docs/protocol.md ("Checkpoints", cost): the same case run
without and with checkpoints, alternately, in one invocation; per run the wall time, the time
spent writing checkpoints (`timings_s.checkpoint` of summary.json), the size of one checkpoint
(`counts.checkpoint_bytes`) and the particle count; then the ratio of the median wall times.

Usage: checkpoint_cost.py OUT_DIR [--repeats R] [--every T] [-- --set KEY=VALUE ...]

Runs `./target/release/coordinator run cases/paper_prism_unresolved/case.toml` (release build,
from the repository root) R times each way (default 1), every T s of simulated time (default
0.05) for the runs with checkpoints. Extra arguments after `--` go to every run (e.g.
`--set fluid.particle_diameter_m=0.005` for the paper's 128 000 particles). No numpy needed.
"""
import json
import os
import statistics
import subprocess
import sys


def run(out, extra, every):
    cmd = ["./target/release/coordinator", "run", "cases/paper_prism_unresolved/case.toml",
           "--out", out, "--quiet", "--overwrite"] + extra
    if every is not None:
        cmd += ["--checkpoint-every-s", str(every)]
    subprocess.run(cmd, check=True)
    s = json.load(open(os.path.join(out, "summary.json")))
    return {
        "wall": s["wall_time_s"],
        "ckpt": s["timings_s"]["checkpoint"],
        "bytes": s["counts"].get("checkpoint_bytes", 0),
        "particles": s["counts"]["particles"] + s["counts"].get("solid_particles", 0),
    }


def main():
    args = sys.argv[1:]
    extra = []
    if "--" in args:
        k = args.index("--")
        args, extra = args[:k], args[k + 1:]
    out, repeats, every = args[0], 1, 0.05
    if "--repeats" in args:
        repeats = int(args[args.index("--repeats") + 1])
    if "--every" in args:
        every = float(args[args.index("--every") + 1])
    rows = []
    for r in range(repeats):
        for label, ev in [("without", None), ("with", every)]:
            res = run(os.path.join(out, f"{label}_{r}"), extra, ev)
            rows.append((label, res))
            print(f"{label} checkpoints, run {r + 1}: {res}", file=sys.stderr)
    print("| run | wall s | writing checkpoints s | share of wall | bytes per checkpoint "
          "| bytes per 10^5 particles |")
    print("|---|---|---|---|---|---|")
    for label, res in rows:
        per = res["bytes"] / res["particles"] * 1e5 if res["bytes"] else 0
        print(f"| {label} | {res['wall']:.1f} | {res['ckpt']:.2f} | "
              f"{100 * res['ckpt'] / res['wall']:.2f} % | {res['bytes'] / 1e6:.1f} MB | "
              f"{per / 1e6:.1f} MB |")
    wo = statistics.median(r["wall"] for l, r in rows if l == "without")
    wi = statistics.median(r["wall"] for l, r in rows if l == "with")
    print(f"\nmedian wall time with / without checkpoints: {wi / wo:.4f}")


if __name__ == "__main__":
    main()
