#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""End-to-end error against bake time (docs/accuracy.md "Quality presets"): what an engine shows, at
held-out free-air points, against exact irradiance, for many bake settings per scene.

  scripts/chart_end_to_end.py [--probebake BIN] [--out docs/end_to_end] [--scenes a.gltf,...]
        [--settings REGEX] [--sky R,G,B]

(a scene is a bundled scene's name, or any scene's path, baked under --sky, default none.)

For every scene and setting this bakes (2 threads; time = the whole bake's wall time as
probebake reports it, "baked ... in X s", plus placement and cells), then runs
`probebake evaluate --count 256 --samples 16384` (the same points for every setting;
`--eval-samples` sets the paths). Settings
sweep grid divisions, adaptive levels, probe refinement and the per-probe noise target and
sample range (the octree rows with one feature level, as the presets); the three quality
presets are marked. Error: the per-point max of
|E_file - E_exact| / peak over 26 normals x RGB, median and p95 over points, and the RMS over
all values. The Pareto front (time against p95) is drawn per scene. Writes OUT.csv and, with
matplotlib, OUT.png.

The p95 of 256 points is a noisy statistic (the 13th-worst point): each row also gets its 90%
bootstrap interval (p95_lo, p95_hi; 2000 resamples of the points), drawn as error bars, and for
each preset the script names the settings that beat it in time and whose p95 is lower beyond
the paired bootstrap's 90% interval of the difference (the same points for every setting):
"dominated beyond noise". Settings that beat it only within the noise are listed apart.
"""
import argparse
import csv
import json
import os
import random
import re
import subprocess
import tempfile
import time

from chart_util import pyplot, save_chart, write_csv

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENES = [("cornell_box.gltf", "0,0,0"), ("two_rooms.gltf", "0,0,0"), ("open_sky.gltf", "1,1,1"),
          ("sunlit_object.gltf", "0.3,0.35,0.4")]
SETTINGS = [("preset draft", ["--quality", "draft"]),
            ("preset default", ["--quality", "default"]),
            ("preset final", ["--quality", "final"])]
for d in (8, 12, 16, 24):
    for te, mn in ((0.01, 256), (0.03, 128), (0.05, 128), (0.1, 64)):
        SETTINGS.append(("div %d, noise %g" % (d, te),
                         ["--grid-divisions", str(d), "--adaptive-levels", "0", "--target-error", "0",
                          "--noise-target", str(te), "--min-samples", str(mn), "--max-samples", "16384"]))
for d in (16, 24, 32):
    SETTINGS.append(("div %d, adaptive 1" % d,
                     ["--grid-divisions", str(d), "--adaptive-levels", "1", "--feature-levels", "1",
                      "--target-error", "0",
                      "--noise-target", "0.05", "--min-samples", "128"]))
SETTINGS += [("div 8, adaptive 2", ["--grid-divisions", "8", "--adaptive-levels", "2",
                                    "--target-error", "0", "--noise-target", "0.05",
                                    "--min-samples", "128"]),
             ("div 8, refine 0.05", ["--grid-divisions", "8", "--adaptive-levels", "0", "--refine-error", "0.05",
                                     "--target-error", "0", "--noise-target", "0.05",
                                     "--min-samples", "128"])]


BOOTSTRAP = 2000


def p95_of(values):
    s = sorted(values)
    return s[int(0.95 * len(s))]


def resamples(n, seed=1):
    rng = random.Random(seed)
    return [[rng.randrange(n) for _ in range(n)] for _ in range(BOOTSTRAP)]


def interval(samples):
    s = sorted(samples)
    return s[int(0.05 * len(s))], s[int(0.95 * len(s)) - 1]


def pareto(rows):
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: r["seconds"]):
        if r["p95"] < best:
            front.append(r)
            best = r["p95"]
    return front


def front_verdicts(rows, draws, per_point):
    """Prints, for each preset, the settings that beat it in time with a p95 lower beyond the
    paired bootstrap's 90% interval, and those lower only within it."""
    for r in rows:
        if not r["setting"].startswith("preset"):
            continue
        mine = per_point[(r["scene"], r["setting"])]
        beyond, within = [], []
        for o in rows:
            if o["scene"] != r["scene"] or o is r or not (o["seconds"] < r["seconds"]) or not (o["p95"] < r["p95"]):
                continue
            theirs = per_point[(o["scene"], o["setting"])]
            lo, hi = interval([p95_of([mine[i] for i in d]) - p95_of([theirs[i] for i in d])
                               for d in draws[r["scene"]]])
            (beyond if lo > 0 else within).append("%s (%.2f s, %.2f%%; difference 90%% CI %.2f..%.2f)" % (
                o["setting"], o["seconds"], 100 * o["p95"], 100 * lo, 100 * hi))
        print("%s %s: %s" % (r["scene"], r["setting"],
                             "on the p95 front beyond noise" if not beyond else
                             "dominated beyond noise by " + "; ".join(beyond)))
        if within:
            print("    faster with a lower p95 only within the noise: " + "; ".join(within))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--probebake", default=os.path.join(ROOT, "build", "apps", "probebake"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "end_to_end"))
    ap.add_argument("--scenes", default=",".join(s for s, _ in SCENES))
    ap.add_argument("--sky", default="0,0,0", help="sky radiance r,g,b of a scene given by path")
    ap.add_argument("--settings", default=None,
                    help="only the settings whose label matches this regular expression "
                         "(for a large scene)")
    ap.add_argument("--eval-samples", default="16384",
                    help="paths per held-out point for its exact irradiance (the truth's own noise "
                         "enters every setting's p95 alike; shared zdm2 needs 131072)")
    ap.add_argument("--from-csv", action="store_true", help="only redraw OUT.png from OUT.csv")
    a = ap.parse_args()
    skies = dict(SCENES)
    rows = []
    draws, per_point = {}, {}  # per scene: bootstrap resamples; per row: each point's max
    if a.from_csv:
        with open(a.out + ".csv") as f:
            for r in csv.DictReader(f):
                rows.append({k: (v if k in ("scene", "setting") else float(v)) for k, v in r.items()})
        a.scenes = ",".join(dict.fromkeys(r["scene"] for r in rows))
    with tempfile.TemporaryDirectory() as tmp:
        for scene in ([] if a.from_csv else a.scenes.split(",")):
            # A bundled scene by name, or any scene by its path (then under --sky), recorded by
            # its file name: the CSV names no machine's paths.
            path = scene if os.sep in scene else os.path.join(ROOT, "scenes", scene)
            name = os.path.basename(scene)
            sky = skies.get(scene, a.sky)
            for label, args in SETTINGS:
                if a.settings and not re.search(a.settings, label):
                    continue
                out, rep = os.path.join(tmp, "p.bin"), os.path.join(tmp, "r.json")
                start = time.monotonic()
                subprocess.run([a.probebake, "-q", path, "-o", out, "--sky", sky, "--threads", "2",
                                "--report", rep] + args, check=True)
                seconds = time.monotonic() - start
                e = json.loads(subprocess.run(
                    [a.probebake, "evaluate", "-q", out, path, "--sky", sky, "--count", "256",
                     "--samples", a.eval_samples, "--all-points", "--json", "-"], capture_output=True,
                    text=True, check=True).stdout)
                maxes = [pt["max"] for pt in e["all_points"]]
                if name not in draws:
                    draws[name] = resamples(len(maxes))
                lo, hi = interval([p95_of([maxes[i] for i in d]) for d in draws[name]])
                rows.append({"scene": name, "setting": label, "seconds": seconds,
                             "probes": json.load(open(rep))["probes"]["count"],
                             "bytes": os.path.getsize(out), "rms": e["rms"],
                             "median": e["per_point_max"]["median"], "p95": e["per_point_max"]["p95"],
                             "max": e["max"], "representation": e["split_rms"]["representation"],
                             "interpolation": e["split_rms"]["interpolation"],
                             "leak": e["split_rms"]["leak"], "p95_lo": lo, "p95_hi": hi})
                per_point[(name, label)] = maxes
                print("%-18s %-22s %7.2f s %6d probes  rms %.2f%%  median %.2f%%  p95 %.2f%%" % (
                    name, label, seconds, rows[-1]["probes"], 100 * e["rms"],
                    100 * rows[-1]["median"], 100 * rows[-1]["p95"]), flush=True)
    if not a.from_csv:
        write_csv(a.out + ".csv", rows)
        front_verdicts(rows, draws, per_point)
    plt = pyplot()
    if plt is None:
        print("matplotlib missing: wrote %s.csv only" % a.out)
        return 0
    scenes = [os.path.basename(s) for s in a.scenes.split(",")]
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4.5), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        rs = [r for r in rows if r["scene"] == scene]
        ax.scatter([r["seconds"] for r in rs], [100 * r["p95"] for r in rs], s=14, c="tab:blue",
                   label="p95 of per-point max")
        if all("p95_lo" in r for r in rs):
            ax.errorbar([r["seconds"] for r in rs], [100 * r["p95"] for r in rs],
                        yerr=[[100 * (r["p95"] - r["p95_lo"]) for r in rs],
                              [100 * (r["p95_hi"] - r["p95"]) for r in rs]],
                        fmt="none", ecolor="tab:blue", alpha=0.35, lw=0.8,
                        label="p95's 90% bootstrap interval")
        ax.scatter([r["seconds"] for r in rs], [100 * r["median"] for r in rs], s=10, c="tab:gray",
                   marker="x", label="median of per-point max")
        f = pareto(rs)
        ax.plot([r["seconds"] for r in f], [100 * r["p95"] for r in f], c="tab:blue", lw=1,
                label="Pareto front (p95)")
        for r in rs:
            if r["setting"].startswith("preset"):
                ax.scatter([r["seconds"]], [100 * r["p95"]], s=80, facecolors="none",
                           edgecolors="tab:red")
                ax.annotate(r["setting"][7:], (r["seconds"], 100 * r["p95"]), fontsize=8,
                            xytext=(4, 4), textcoords="offset points", color="tab:red")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(bottom=0.1)  # a median of 0 (points in a dark room) stays off the chart
        ax.set_xlabel("bake time (s, 2 threads)")
        ax.set_ylabel("end-to-end error, % of the point's peak")
        ax.set_title(scene)
    save_chart(fig, axes[0], a.out, legend_size=7, dpi=110)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
