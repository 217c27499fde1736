#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""The scale table (docs/scale.md): default-quality bakes of the generated scale scenes
(scripts/make_scale_scenes.py) at about 10k, 100k and 1M probes, each with --report; prints
probes, triangles, peak memory, the time of each stage and bytes per probe as Markdown, and
keeps the reports and logs in the scale folder (docs/scale.csv gets the rows).

Usage: scripts/scale_table.py [--probebake build/apps/probebake] [--out build/scale]
                              [--runs rooms:10000,rooms:100000,rooms:1000000,dense:10000]
The 1M-probe runs take tens of minutes on a 2-core machine.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

from chart_util import ROOT, add_probebake_arg

VOLUME = {"rooms": 32.0 * 3.0 * 32.0, "dense": 40.0 * 8.0 * 40.0}  # m^3 the grid spans


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_probebake_arg(ap)
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "scale"))
    ap.add_argument("--runs", default="rooms:10000,rooms:100000,rooms:1000000,dense:10000")
    ap.add_argument("--reuse", action="store_true",
                    help="take the report of a run that already has one (its total_seconds as the time)")
    args = ap.parse_args()
    if not os.path.exists(os.path.join(args.out, "dense.gltf")):
        subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_scale_scenes.py"),
                        "--out", args.out], check=True)
    rows = []
    for run in args.runs.split(","):
        scene, target = run.split(":")
        spacing = (VOLUME[scene] / float(target)) ** (1.0 / 3.0)
        name = f"{scene}_{target}"
        report = os.path.join(args.out, name + ".json")
        cmd = [args.probebake, os.path.join(args.out, scene + ".gltf"), "-o",
               os.path.join(args.out, name + ".bin"), "--spacing", f"{spacing:.4f}",
               "--max-probes", "20000000", "--report", report, "-q"]
        reused = args.reuse and os.path.exists(report)
        if not reused:
            print("$", " ".join(cmd), flush=True)
            start = time.time()
            subprocess.run(cmd, check=True)
            wall = time.time() - start
        with open(report) as f:
            j = json.load(f)
        if reused:
            wall = j["bake"]["total_seconds"]
        b = j["bake"]
        probes = j["probes"]["count"]
        size = os.path.getsize(os.path.join(args.out, name + ".bin"))
        stages = {s["name"]: s for s in b["stages"]}
        row = {"scene": scene, "probes": probes, "triangles": j["scene_counts"]["triangles_kept"],
               "peak_GB": b["peak_bytes"] / 1e9, "estimate_GB": b["memory_estimate_bytes"] / 1e9,
               "wall_s": wall, "bytes_per_probe": size / max(1, probes)}
        for key, label in (("placement", "placement"), ("cells", "cells"), ("radiance cache", "cache"),
                           ("bake and depth maps", "bake"), ("slices in", "slices"),
                           ("priority and target rounds", "rounds"),
                           ("probe file", "file")):
            s = stages.get(key, {"seconds": 0, "peak_bytes": 0})
            row[label + "_s"] = s["seconds"]
            row[label + "_GB"] = s["peak_bytes"] / 1e9
        rows.append(row)
        print(row, flush=True)
    with open(os.path.join(ROOT, "docs", "scale.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in r.items()})
    print("\n| scene | probes | triangles | peak GB (estimate) | placement | cells | cache | bake + depth maps | slices in | target rounds | file | total | bytes/probe |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['scene']} | {r['probes']:,} | {r['triangles']:,} | {r['peak_GB']:.2f} ({r['estimate_GB']:.2f}) | "
              f"{r['placement_s']:.1f} s | {r['cells_s']:.1f} s | {r['cache_s']:.1f} s | {r['bake_s']:.0f} s | "
              f"{r['slices_s']:.0f} s | {r['rounds_s']:.0f} s | {r['file_s']:.1f} s | {r['wall_s']:.0f} s | {r['bytes_per_probe']:,.0f} |")


if __name__ == "__main__":
    main()
