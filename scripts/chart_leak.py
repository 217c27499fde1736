#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Light leaking through a wall, with and without visibility (README, the leak chart).

  scripts/chart_leak.py [--probebake BIN] [--out docs/leak]

Bakes scenes/two_rooms.gltf (lit room x < 0, dark room x > 0, 2 cm wall at x = 0, probes
0.5 m apart with planes at x = +-0.25, given as --positions) and samples the run-time interpolation along
y = 1, z = 0.1 with `probebake sample`: the mean over the 6 axis normals of the irradiance
(luminance), relative to the lit room at x = -0.6. Curves: no visibility, and depth-moment
maps of 16 x 16 and 32 x 32 texels. Writes OUT.csv and OUT.png (matplotlib).
"""
import argparse
import csv
import itertools
import json
import math
import os
import subprocess
import tempfile

from chart_util import pyplot, save_chart

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def level(pb, path, x, extra):
    out = subprocess.run([pb, "sample", path, "--at", "%g,1,0.1" % x, "--json"] + extra,
                         capture_output=True, text=True, check=True).stdout
    d = json.loads(out)
    lums = [max(0.0, 0.2126 * v["lux"][0] + 0.7152 * v["lux"][1] + 0.0722 * v["lux"][2])
            for v in d["irradiance"].values()]
    return sum(lums) / len(lums)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probebake", default=os.path.join(ROOT, "build", "apps", "probebake"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "leak"))
    a = ap.parse_args()
    xs = [round(-0.5 + 0.01 * i, 3) for i in range(101)]
    curves = {}
    scene = os.path.join(ROOT, "scenes", "two_rooms.gltf")
    with tempfile.TemporaryDirectory() as tmp:
        # Probes at the centres of 0.5 m cells over the bounds (as tests/visibility_test.cpp):
        # planes at x = +-0.25, so cells straddle the wall (the default grid puts a layer of
        # probes beside each side of the wall, and no cell would).
        gltf = json.load(open(scene))  # untransformed nodes: the bounds are the accessors'
        acc = [gltf["accessors"][p["attributes"]["POSITION"]] for m in gltf["meshes"] for p in m["primitives"]]
        lo = [min(x["min"][k] for x in acc) for k in range(3)]
        hi = [max(x["max"][k] for x in acc) for k in range(3)]
        n = [max(2, math.ceil((hi[k] - lo[k]) / 0.5 - 1e-9)) for k in range(3)]
        pts = [[lo[k] + (hi[k] - lo[k]) * (c[k] + 0.5) / n[k] for k in range(3)]
               for c in itertools.product(*(range(m) for m in n))]
        positions = os.path.join(tmp, "positions.json")
        json.dump(pts, open(positions, "w"))
        for res in (16, 32):
            path = os.path.join(tmp, "r%d.bin" % res)
            subprocess.run([a.probebake, "-q", scene, "-o", path, "--positions", positions,
                            "--samples", "1024", "--visibility-resolution", str(res)], check=True)
            if res == 16:
                lit = level(a.probebake, path, -0.6, ["--no-visibility"])
                curves["no visibility"] = [level(a.probebake, path, x, ["--no-visibility"]) / lit for x in xs]
            curves["visibility %dx%d" % (res, res)] = [level(a.probebake, path, x, []) / lit for x in xs]
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x"] + list(curves))
        for i, x in enumerate(xs):
            w.writerow([x] + [c[i] for c in curves.values()])
    for name, c in curves.items():
        for x in (0.02, 0.05, 0.1, 0.2):
            print("%-20s x = %.2f m: %.3f%% of the lit room" % (name, x, 100 * c[xs.index(x)]))
    plt = pyplot()
    if plt is None:
        return
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for name, c in curves.items():
        ax.semilogy(xs, [max(v, 1e-6) * 100 for v in c], label=name)
    ax.axvspan(-0.01, 0.01, color="grey", alpha=0.4, label="wall")
    ax.axhline(2, color="red", lw=0.8, ls="--", label="2%")
    ax.set_xlabel("x (m): lit room < 0 < dark room")
    ax.set_ylabel("irradiance, % of the lit room")
    ax.set_title("Two rooms, probes 0.5 m apart: light leaking through the wall")
    save_chart(fig, [ax], a.out)


if __name__ == "__main__":
    main()
