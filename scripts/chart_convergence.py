#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Error against time for the bake's estimators on the bundled Cornell box (docs/performance.md "How it bakes, and how well").

  scripts/chart_convergence.py [--probebake BIN] [--out docs/convergence]

Probes: 27 points in free air above the blocks. Reference: the unbiased MIS estimator (no radiance cache) at
2^18 paths per probe (its own standard error is printed). Each estimator is baked at
16 ... 16384 paths per probe with a fixed count; error = RMS over probes, 6 axis normals and
3 channels (and over --seeds seeds) of E - E_ref, relative to the mean reference irradiance;
time = the bake's own wall time (probebake's "baked ... in X s"), 2 threads, mean over seeds. Writes OUT.csv and, when matplotlib is
present (Debian: python3-matplotlib), OUT.png.
"""
import argparse
import json
import math
import os
import re
import subprocess
import tempfile

from chart_util import pyplot, save_chart, write_csv
from probe_irradiance import AXES, axis_irradiance

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
METHODS = [
    ("plain MC", ["--estimator", "plain", "--radiance-cache", "off"]),
    ("low-discrepancy", ["--estimator", "ld", "--radiance-cache", "off"]),
    ("LD + NEE", ["--estimator", "nee", "--radiance-cache", "off"]),
    ("LD + NEE + MIS", ["--estimator", "mis", "--radiance-cache", "off"]),
    ("MIS + probe feedback (3 passes)", ["--estimator", "mis", "--feedback-passes", "3"]),
    ("MIS + radiance cache (bounce)", ["--estimator", "mis", "--radiance-cache", "bounce"]),
]


def bake(pb, scene, positions, out, args):
    r = subprocess.run([pb, scene, "-o", out, "--positions", positions, "--threads", "2"] + args,
                       capture_output=True, text=True, check=True)
    seconds = float(re.search(r"baked \d+ probes in ([0-9.eE+-]+) s", r.stderr).group(1))
    with open(positions) as f:
        points = json.load(f)
    return seconds, [[v for axis in AXES for v in e[axis]]
                     for e in axis_irradiance(pb, out, points)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probebake", default=os.path.join(ROOT, "build", "apps", "probebake"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "convergence"))
    ap.add_argument("--reference-samples", type=int, default=1 << 18)
    ap.add_argument("--seeds", type=int, default=4)
    a = ap.parse_args()
    scene = os.path.join(ROOT, "scenes", "cornell_box.gltf")
    pts = [[x, y, z] for y in (0.40, 0.46, 0.52) for z in (-0.2, 0.0, 0.2) for x in (-0.2, 0.0, 0.2)]
    with tempfile.TemporaryDirectory() as tmp:
        pos = os.path.join(tmp, "pos.json")
        json.dump(pts, open(pos, "w"))
        _, ref = bake(a.probebake, scene, pos, os.path.join(tmp, "ref.bin"),
                      ["--samples", str(a.reference_samples), "--radiance-cache", "off"])
        mean_ref = sum(sum(p) for p in ref) / (len(ref) * len(ref[0]))
        rows = []
        for name, args in METHODS:
            for n in (16, 64, 256, 1024, 4096, 16384):
                sq, secs = [], 0.0
                for seed in range(1, a.seeds + 1):  # RMS over seeds: one seed is one draw
                    t, est = bake(a.probebake, scene, pos, os.path.join(tmp, "e.bin"),
                                  args + ["--samples", str(n), "--seed", str(seed)])
                    secs += t / a.seeds
                    sq += [(e - r) ** 2 for pe, pr in zip(est, ref) for e, r in zip(pe, pr)]
                err = math.sqrt(sum(sq) / len(sq)) / mean_ref
                rows.append({"method": name, "samples": n, "seconds": secs, "rel_rms_error": err})
                print("%-34s %6d samples  %8.4f s  error %.4f%%" % (name, n, secs, 100 * err))
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    write_csv(a.out + ".csv", rows)
    plt = pyplot()
    if plt is None:
        print("matplotlib not found: wrote %s.csv only" % a.out)
        return
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for name, _ in METHODS:
        rs = [r for r in rows if r["method"] == name]
        ax.loglog([r["seconds"] for r in rs], [100 * r["rel_rms_error"] for r in rs], "o-", label=name)
        for r in rs:
            ax.annotate(str(r["samples"]), (r["seconds"], 100 * r["rel_rms_error"]), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("bake time, 27 probes, 2 threads (s)")
    ax.set_ylabel("RMS irradiance error (% of mean)")
    ax.set_title("Cornell box: error against time (labels: paths per probe)")
    save_chart(fig, [ax], a.out)


if __name__ == "__main__":
    main()
