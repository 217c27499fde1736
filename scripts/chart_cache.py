#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Error against bake time with and without the radiance cache, against Cycles (docs/performance.md "Radiance cache").

  scripts/chart_cache.py [--reference DIR] [--probebake BIN] [--divisions G] [--out docs/radiance_cache]

For every same-convention case of the shared reference (the team's shared/reference folder, not
part of this repository; exit 77 without it) this bakes the reference points *together with* a
G-division grid of probes over the scene, so the cache's one-off cost is shared as in a real
bake, at a ladder of fixed path counts for each method: full MIS paths (today's bake), the cache
after one bounce (`--radiance-cache bounce`) and at the first hit (`hit`). Error: per axis and
channel |E_ours - E_Cycles| / the point's largest E_Cycles, L2 against Cycles' L2 projection
(`irradiance_6dir_from_sh`), RMS over every reference point; time: the sum over cases of the
bakes' own wall time ("baked ... in X s"). Prints the time each method needs for 1% and 0.5%
(log-log interpolation) and the ratios; writes OUT.csv and OUT.png (python3-matplotlib).
Cycles' time is the reference's own (timing_s.probes_total per probe) times the probes baked.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile

from chart_util import add_reference_args, pyplot, reference_missing, save_chart, write_csv
from compare_reference import cases
from probe_irradiance import AXES, axis_irradiance

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
METHODS = [
    ("MIS paths (no cache)", ["--radiance-cache", "off"], (256, 1024, 4096, 16384)),
    ("cache after one bounce", ["--radiance-cache", "bounce"], (64, 256, 1024, 4096)),
    ("cache at the first hit", ["--radiance-cache", "hit"], (64, 256, 1024, 4096)),
]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return r


def grid_points(pb, scene, bg, divisions, ref_points, tmp):
    """The scene's default grid at `divisions`; a scene with no geometry gets the same count
    of points over its reference points' bounds, 1 m larger on every side."""
    out = os.path.join(tmp, "grid.bin")
    r = subprocess.run([pb, "-q", scene, "-o", out, "--grid-divisions", str(divisions), "--samples", "1",
                        "--sh-order", "2", "--visibility-resolution", "0", "--sky", bg],
                       capture_output=True, text=True)
    if r.returncode != 0 and "no geometry" in r.stderr:
        lo = [min(p[k] for p in ref_points) - 1 for k in range(3)]
        hi = [max(p[k] for p in ref_points) + 1 for k in range(3)]
        d = divisions
        return [[lo[0] + (hi[0] - lo[0]) * (i + 0.5) / d, lo[1] + (hi[1] - lo[1]) * (j + 0.5) / d,
                 lo[2] + (hi[2] - lo[2]) * (k + 0.5) / d] for i in range(d) for j in range(d) for k in range(d)]
    if r.returncode != 0:
        sys.exit("failed (%d): %s" % (r.returncode, r.stderr))
    info = json.loads(run([pb, "info", "--json", "--probes", out]).stdout)
    return [p["position"] for p in info["probes"]]


def interpolate(points, target):
    """Time at which the error falls to `target`, log-log between the ladder's rungs."""
    pts = sorted(points)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 >= target >= e1 and e0 > e1:
            f = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e1))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_reference_args(ap)
    ap.add_argument("--divisions", type=int, default=10)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "radiance_cache"))
    a = ap.parse_args()
    if reference_missing(a):
        return 77
    rows, cycles_seconds, probes_baked = [], 0.0, 0
    with tempfile.TemporaryDirectory() as tmp:
        for scene, probes, result, bg, case in cases(a.reference):
            if "single_sided" in case:
                continue  # a convention difference, not the estimator (compare_reference.py)
            ref = json.load(open(os.path.join(a.reference, result)))
            scene_path = os.path.join(a.reference, scene)
            sky = ",".join([bg] * 3)
            ref_points = [p["position"] for p in json.load(open(os.path.join(a.reference, probes)))["probes"]]
            grid = [g for g in grid_points(a.probebake, scene_path, sky, a.divisions, ref_points, tmp)
                    if min(math.dist(g, r) for r in ref_points) > 1e-3]
            pos = os.path.join(tmp, "pos.json")
            json.dump(grid + ref_points, open(pos, "w"))
            probes_baked += len(grid) + len(ref_points)
            timing = ref.get("timing_s", {})
            if "probes_total" in timing:
                cycles_seconds += timing["probes_total"] / len(ref["probes"]) * (len(grid) + len(ref_points))
            for name, args, ladder in METHODS:
                for n in ladder:
                    out = os.path.join(tmp, "p.bin")
                    r = run([a.probebake, scene_path, "-o", out, "--positions", pos, "--sky", sky,
                             "--samples", str(n), "--sh-order", "2", "--visibility-resolution", "0",
                             # against Cycles' L2 projection: L2 only, punctual lights in the SH
                             # (exact lobes, the default since format 1.2, read 6% off it)
                             "--punctual", "sh", "--threads", "2"] + args)
                    secs = float(re.search(r"baked \d+ probes in ([0-9.eE+-]+) s", r.stderr).group(1))
                    ours = axis_irradiance(a.probebake, out, ref_points)
                    sq = []
                    for e_axes, theirs in zip(ours, ref["probes"]):
                        ref_e = theirs["irradiance_6dir_from_sh"]
                        emax = max(max(v) for v in ref_e.values())
                        sq += [((e_axes[ax][ch] - ref_e[ax][ch]) / emax) ** 2 for ax in AXES for ch in range(3)]
                    rows.append({"case": case, "method": name, "samples": n, "seconds": secs,
                                 "probes": len(grid) + len(ref_points), "sum_sq": sum(sq), "count": len(sq)})
                    print("%-28s %-24s %6d paths %7.2f s  RMS %.3f%%" % (
                        case, name, n, secs, 100 * math.sqrt(sum(sq) / len(sq))), flush=True)
    summary = []
    for name, _, ladder in METHODS:
        for n in ladder:
            rs = [r for r in rows if r["method"] == name and r["samples"] == n]
            err = math.sqrt(sum(r["sum_sq"] for r in rs) / sum(r["count"] for r in rs))
            summary.append({"method": name, "samples": n, "seconds": sum(r["seconds"] for r in rs),
                            "rms_error": err})
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    write_csv(a.out + ".csv", summary)
    print("\n%d probes over all cases; Cycles would take %.0f s for them" % (probes_baked, cycles_seconds))
    print("| method | paths | seconds | RMS error |\n|---|---:|---:|---:|")
    for s in summary:
        print("| %s | %d | %.2f | %.3f%% |" % (s["method"], s["samples"], s["seconds"], 100 * s["rms_error"]))
    curves = {name: [(s["seconds"], s["rms_error"]) for s in summary if s["method"] == name]
              for name, _, _ in METHODS}
    base = METHODS[0][0]
    for target in (0.01, 0.005):
        t0 = interpolate(curves[base], target)
        for name, _, _ in METHODS:
            t = interpolate(curves[name], target)
            print("to %.1f%%: %-24s %8.2f s  (%.1fx faster than %s)" % (
                100 * target, name, t, t0 / t if t == t else float("nan"), base))
    plt = pyplot()
    if plt is None:
        print("matplotlib not found: wrote %s.csv only" % a.out)
        return 0
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for name, _, _ in METHODS:
        pts = sorted(curves[name])
        ax.loglog([p[0] for p in pts], [100 * p[1] for p in pts], "o-", label=name)
    if cycles_seconds > 0:
        ax.axvline(cycles_seconds, color="grey", ls="--", label="Cycles, same probes (its reference noise)")
    ax.axhline(1.0, color="k", lw=0.5)
    ax.axhline(0.5, color="k", lw=0.5)
    ax.set_xlabel("bake time, s (2 threads; %d probes over %d reference scenes)" % (probes_baked, len({r["case"] for r in rows})))
    ax.set_ylabel("RMS error against Cycles, % of the point's peak")
    ax.set_title("Radiance cache: error against time at the reference points")
    save_chart(fig, [ax], a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
