#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Speed against accuracy at the reference points: probebake's file against Cycles itself.

  scripts/cycles_cost.py [--case sunlit_object] [--probebake BIN] [--blender blender]
        [--tool .../cycles_probe_reference.py] [--out docs/cycles_cost]

The error that counts is what a reader gets at a point: for probebake, its file read at the
reference points (interpolated, with visibility: `probebake sample`) after a bake that was not
given them; for Cycles, a panorama rendered at each point. Both against the reference
(tests/reference/CASE.cycles.json: Cycles at 1024 x 512, 64 samples x 4 passes), as
|E - E_ref| over 6 axes x RGB / the point's peak: RMS and max over the points.
- probebake: the quality presets and two fixed grids; time = the whole bake (2 threads), for
  every point of the scene at once.
- Cycles (the team's tool, Blender from Debian's package; never a build dependency): lower
  panorama sizes and sample counts; time = the tool's own probe time, for these points only
  (Cycles renders one panorama per point). Its error at the reference's own settings is
  measured against a second run with another seed, so it is not zero by construction.

Writes OUT.csv and, with matplotlib, OUT.png. Exit 77 when Blender or the tool is missing.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

from chart_util import ROOT, add_probebake_arg, pyplot, save_chart, write_csv
from probe_irradiance import AXES, axis_irradiance

PROBEBAKE_SETTINGS = [("probebake draft", ["--quality", "draft"]),
                      ("probebake default", []),
                      ("probebake final", ["--quality", "final"]),
                      ("probebake div 32", ["--grid-divisions", "32"])]
CYCLES_SETTINGS = [(128, 4, 1), (256, 16, 4), (512, 64, 4), (1024, 64, 4)]


def errors(points_e, ref):
    """RMS and max of |E - E_ref| / the point's peak over the points, axes and channels."""
    sq, n, worst = 0.0, 0, 0.0
    for e, r in zip(points_e, ref["probes"]):
        exact = r["irradiance_6dir_exact"]
        peak = max(max(v) for v in exact.values())
        for axis in AXES:
            for c in range(3):
                d = (e[axis][c] - exact[axis][c]) / peak
                sq += d * d
                n += 1
                worst = max(worst, abs(d))
    return math.sqrt(sq / n), worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="sunlit_object")
    add_probebake_arg(ap)
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--tool", default=os.path.join(ROOT, "..", "shared", "reference",
                                                   "cycles_probe_reference.py"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "cycles_cost"))
    a = ap.parse_args()
    folder = os.path.join(ROOT, "tests", "reference")
    ref_path = os.path.join(folder, a.case + ".cycles.json")
    ref = json.load(open(ref_path))
    scene = os.path.join(ROOT, "scenes", a.case + ".gltf")
    probes = os.path.join(folder, a.case + ".probes.json")
    sky = ",".join(str(v) for v in ref["background"])
    points = [p["position_gltf"] for p in ref["probes"]]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, args in PROBEBAKE_SETTINGS:
            out, rep = os.path.join(tmp, "p.bin"), os.path.join(tmp, "r.json")
            start = time.monotonic()
            subprocess.run([a.probebake, "-q", scene, "-o", out, "--sky", sky, "--threads", "2",
                            "--report", rep] + args, check=True)
            seconds = time.monotonic() - start
            rms, worst = errors(axis_irradiance(a.probebake, out, points, visibility=True), ref)
            rows.append({"method": "probebake", "setting": label, "seconds": seconds,
                         "probes": json.load(open(rep))["probes"]["count"], "rms": rms, "max": worst})
            print("%-22s %8.2f s  RMS %.3f%%  max %.3f%%" % (label, seconds, 100 * rms, 100 * worst),
                  flush=True)
        if not shutil.which(a.blender) or not os.path.exists(a.tool):
            print("Blender or the reference tool is missing: Cycles skipped")
            if not rows:
                return 77
        else:
            for res, samples, passes in CYCLES_SETTINGS:
                out = os.path.join(tmp, "c.json")
                subprocess.run([a.blender, "-b", "--python-exit-code", "1", "-P", a.tool, "--",
                                scene, probes, out, "--background"] + [str(v) for v in ref["background"]] +
                               ["--res", str(res), "--samples", str(samples), "--passes", str(passes),
                                "--seed", "7"], check=True, capture_output=True)
                c = json.load(open(out))
                e = [{axis: p["irradiance_6dir_exact"][axis] for axis in AXES} for p in c["probes"]]
                rms, worst = errors(e, ref)
                seconds = c["timing_s"]["probes_total"]
                label = "Cycles %d px, %d samples" % (res, samples)
                rows.append({"method": "cycles", "setting": label, "seconds": seconds,
                             "probes": len(points), "rms": rms, "max": worst})
                print("%-22s %8.2f s  RMS %.3f%%  max %.3f%%" % (label, seconds, 100 * rms, 100 * worst),
                      flush=True)
    write_csv(a.out + ".csv", rows)
    plt = pyplot()
    if plt is None:
        print("matplotlib missing: wrote %s.csv only" % a.out)
        return 0
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for method, colour in (("probebake", "tab:blue"), ("cycles", "tab:orange")):
        rs = sorted((r for r in rows if r["method"] == method), key=lambda r: r["seconds"])
        ax.plot([r["seconds"] for r in rs], [100 * r["rms"] for r in rs], "o-", c=colour,
                label=("probebake: one bake, every point" if method == "probebake"
                       else "Cycles: a panorama per point, %d points" % len(points)))
        ax.plot([r["seconds"] for r in rs], [100 * r["max"] for r in rs], "x--", c=colour, lw=0.8,
                label="max" if method == "probebake" else None)
        for r in rs:
            ax.annotate(r["setting"].replace("probebake ", "").replace("Cycles ", ""),
                        (r["seconds"], 100 * r["rms"]), fontsize=7, xytext=(3, -9),
                        textcoords="offset points", color=colour)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("seconds (2 threads)")
    ax.set_ylabel("error at the reference points, % of the point's peak (RMS; x: max)")
    ax.set_title("%s: %d points not given to the baker" % (a.case, len(points)))
    save_chart(fig, [ax], a.out, legend_size=7, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
