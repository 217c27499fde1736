#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes docs/authored_probes.md: probes baked exactly at the Cycles reference points
(`--positions`), read back there, against Cycles' exact irradiance, per quality preset.

  scripts/authored_table.py [--reference DIR] [--probebake BIN] [--out docs/authored_probes.md]

For each preset it runs scripts/compare_reference.py --exact (every case of the team's shared
reference folder and of tests/reference), then tabulates per case the RMS and max of
|E - E_Cycles| / the point's peak over 6 axes x RGB, and the largest stored relative standard
error. Exit 77 when no reference is there.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

from chart_util import add_reference_args, machine, write_page

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PRESETS = ("draft", "default", "final")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_reference_args(ap)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "authored_probes.md"))
    a = ap.parse_args()
    table = {}
    with tempfile.TemporaryDirectory() as tmp:
        for q in PRESETS:
            out = os.path.join(tmp, q + ".csv")
            r = subprocess.run([sys.executable, os.path.join(HERE, "compare_reference.py"), "--exact",
                                "--reference", a.reference, "--probebake", a.probebake,
                                "--csv", out, "--", "--quality", q], capture_output=True, text=True)
            if r.returncode == 77:
                print(r.stdout + r.stderr, end="")
                return 77
            if r.returncode != 0 or not os.path.exists(out):
                print(r.stdout + r.stderr, end="")
                return 1
            for row in csv.DictReader(open(out)):
                if "single_sided" in row["case"]:
                    continue  # a convention probebake does not share (docs/scenes_and_placement.md "Conventions")
                table.setdefault(row["case"], {}).setdefault(q, []).append(
                    (float(row["err_over_max"]), float(row["our_rel_stderr"])))
    lines = [
        "# Authored probes: accuracy where they sit",
        "",
        "Written by `scripts/authored_table.py` (it runs `scripts/compare_reference.py --exact -- "
        "--quality PRESET` on every Cycles reference case). Probes baked at the reference points "
        "with `--positions`, read back at the same points with `probebake sample`: no "
        "interpolation, so the error is the probe's encoding and noise. Units: |E - E_Cycles| / "
        "the point's peak over 6 axes x RGB, Cycles' exact (not band-limited) irradiance; the "
        "largest stored relative standard error beside it.",
        "",
        "Machine: " + machine() + ".",
        "",
        "| case | probes | " + " | ".join("%s RMS / max (SE)" % q for q in PRESETS) + " |",
        "|---|---:|" + "---:|" * len(PRESETS),
    ]
    every = {q: [] for q in PRESETS}
    for case in sorted(table):
        cells = []
        for q in PRESETS:
            rows = table[case].get(q, [])
            every[q] += rows
            if not rows:
                cells.append("-")
                continue
            e = [r[0] for r in rows]
            cells.append("%.2f%% / %.2f%% (%.2f%%)" % (
                100 * math.sqrt(sum(x * x for x in e) / len(e)), 100 * max(abs(x) for x in e),
                100 * max(r[1] for r in rows)))
        probes = len(table[case].get("default", [])) // 18
        lines.append("| %s | %d | %s |" % (case, probes, " | ".join(cells)))
    cells = []
    for q in PRESETS:
        e = [r[0] for r in every[q]]
        cells.append("%.2f%% / %.2f%%" % (100 * math.sqrt(sum(x * x for x in e) / len(e)),
                                          100 * max(abs(x) for x in e)) if e else "-")
    lines.append("| **all** | %d | %s |" % (len(every["default"]) // 18, " | ".join(cells)))
    write_page(a.out, lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
