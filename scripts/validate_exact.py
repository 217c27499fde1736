#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Checks probebake's exact irradiance (the direct cosine-weighted estimate `evaluate` compares
against) with Cycles' `irradiance_6dir_exact` at every shared/reference point.

  scripts/validate_exact.py [--reference DIR] [--probebake BIN] [--samples N]

For each reference case this bakes a probe file at the reference points (only so `evaluate`
has a file), runs `probebake evaluate --points` there with N paths per point, and compares the
6 axis values of `irradiance_exact` with Cycles': the error over the point's peak, and the
z-score against both standard errors combined. Exit 0 always (a report); 77 without the
reference folder.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

from chart_util import add_reference_args, reference_missing
from compare_reference import cases, AXES


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_reference_args(ap)
    ap.add_argument("--samples", type=int, default=65536)
    a = ap.parse_args()
    if reference_missing(a):
        return 77
    print("| case | points | RMS err/peak | max err/peak | max z | our se/peak | Cycles se/peak |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    every = []
    with tempfile.TemporaryDirectory() as tmp:
        for scene, probes, result, bg, case in cases(a.reference):
            if "single_sided" in case:  # a convention difference, not the estimator's
                continue
            ref = json.load(open(os.path.join(a.reference, result)))
            scene_path = os.path.join(a.reference, scene)
            sky = ",".join([bg] * 3)
            out, js = os.path.join(tmp, "p.bin"), os.path.join(tmp, "e.json")
            subprocess.run([a.probebake, "-q", scene_path, "-o", out, "--samples", "64",
                            "--target-error", "0", "--visibility-resolution", "0",
                            "--positions", os.path.join(a.reference, probes), "--sky", sky],
                           check=True)
            subprocess.run([a.probebake, "evaluate", "-q", out, scene_path, "--points",
                            os.path.join(a.reference, probes), "--sky", sky, "--samples",
                            str(a.samples), "--json", js, "--all-points"], check=True)
            ours = json.load(open(js))["all_points"]
            errs, zs, our_se, ref_se = [], [], [], []
            for mine, theirs in zip(ours, ref["probes"]):
                exact = theirs["irradiance_6dir_exact"]
                stderr = theirs["irradiance_6dir_exact_stderr"]
                peak = max(max(v) for v in exact.values())
                for k, axis in enumerate(AXES):
                    for ch in range(3):
                        d = mine["irradiance_exact"][k][ch] - exact[axis][ch]
                        se = math.hypot(mine["irradiance_exact_stderr"][k][ch], stderr[axis][ch])
                        errs.append(d / peak)
                        zs.append(abs(d) / se if se > 0 else (0.0 if abs(d) < 1e-6 * peak else math.inf))
                        our_se.append(mine["irradiance_exact_stderr"][k][ch] / peak)
                        ref_se.append(stderr[axis][ch] / peak)
            every += errs
            print("| %s | %d | %.3f%% | %.3f%% | %.1f | %.3f%% | %.3f%% |" % (
                case, len(ours), 100 * math.sqrt(sum(e * e for e in errs) / len(errs)),
                100 * max(abs(e) for e in errs), max(zs), 100 * max(our_se), 100 * max(ref_se)))
    print("| ALL | | %.3f%% | %.3f%% | | | |" % (
        100 * math.sqrt(sum(e * e for e in every) / len(every)), 100 * max(abs(e) for e in every)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
