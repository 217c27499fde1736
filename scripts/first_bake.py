#!/usr/bin/env python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""The README's first bake, measured: bakes the bundled Cornell box at the default preset with
a debug folder, measures the file with `probebake evaluate` (256 held-out points in free air, 128 where objects stand), converts the
view's tone-mapped preview to docs/first_bake.png and rewrites the README's block between its first-bake markers
with the probes, the time and the error.
  scripts/first_bake.py [--probebake BIN]"""
import argparse
import json
import os
import shutil
import subprocess
import tempfile
import time

from chart_util import ROOT, add_probebake_arg, machine

BEGIN = "<!-- first-bake: written by scripts/first_bake.py -->"
END = "<!-- first-bake: end -->"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_probebake_arg(ap)
    args = ap.parse_args()
    scene = os.path.join(ROOT, "scenes", "cornell_box.gltf")
    with tempfile.TemporaryDirectory() as tmp:
        probes = os.path.join(tmp, "probes.bin")
        start = time.monotonic()
        subprocess.run([args.probebake, "-q", scene, "-o", probes, "--debug-dir", os.path.join(tmp, "debug"),
                        "--png", "--report", os.path.join(tmp, "report.json")], check=True)
        seconds = time.monotonic() - start
        report = json.load(open(os.path.join(tmp, "report.json")))
        ev = os.path.join(tmp, "evaluate.json")
        subprocess.run([args.probebake, "evaluate", "-q", probes, scene, "--count", "256", "--json", ev], check=True)
        e = json.load(open(ev))
        shutil.copyfile(os.path.join(tmp, "debug", "view.png"), os.path.join(ROOT, "docs", "first_bake.png"))
        size = os.path.getsize(probes)
    free, standing = e["bands"]["free_air"], e["bands"]["standing"]
    block = [BEGIN,
             "```",
             "probebake scenes/cornell_box.gltf -o probes.bin --debug-dir debug --png",
             "```",
             "",
             "It places %d probes (an octree grid, finer where walls meet), bakes them in %.1f s and"
             % (report["probes"]["count"], seconds),
             "writes a probe file of %.1f MB. Read as probebake's reader reads it, against exact" % (size / 1e6),
             "irradiance where no probe sits, it is %.2f%% RMS off at %d points in free air (p95 of"
             % (100 * free["rms"], free["points"]),
             "each point's worst normal: %.2f%% of its peak) and %.2f%% RMS (p95 %.2f%%) at %d points"
             % (100 * free["per_point_max"]["p95"], 100 * standing["rms"],
                100 * standing["per_point_max"]["p95"], standing["points"]),
             "where objects stand, 5-50 cm above floors and box tops. `debug/view.png`, the scene lit",
             "by nothing but the probes:",
             "",
             "![The bundled Cornell box lit by its probes](docs/first_bake.png)",
             "",
             "(Measured on %s.)" % machine(),
             END]
    readme = os.path.join(ROOT, "README.md")
    text = open(readme).read()
    a, b = text.index(BEGIN), text.index(END) + len(END)
    open(readme, "w").write(text[:a] + "\n".join(block) + text[b:])
    print("\n".join(block))


if __name__ == "__main__":
    main()
