#!/usr/bin/env python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""What the fit of the probe values (--fit) does to the error an engine shows: each bundled
scene, under the sky it is meant for, baked at the default twice, --fit off and --fit on (the same probes, the same bakes), both
files measured by `probebake evaluate` at the same held-out points of both bands against the
same truth, and what --fit auto decided from its target round. Writes docs/fit.csv and the
table page docs/fit.md.
  scripts/fit_table.py [--probebake BIN] [--scenes a,b] [--count 256] [--standing 128] [--samples 4096]"""
import argparse
import json
import os
import subprocess
import tempfile

from chart_util import ROOT, add_probebake_arg, machine, write_csv, write_page

# Each bundled scene with the sky it is meant for (scripts/make_scenes.py).
SKIES = {"cornell_box": "0,0,0", "two_rooms": "0,0,0", "sunlit_object": "0.3,0.35,0.4",
         "window_room": "1,1,1", "point_light_room": "0,0,0", "open_sky": "1,1,1"}
SCENES = list(SKIES)


def bake(args, scene, out, fit):
    report = out + ".json"
    subprocess.run([args.probebake, os.path.join(ROOT, "scenes", scene + ".gltf"), "-o", out,
                    "--sky", SKIES.get(scene, "0,0,0"), "--fit", fit, "--report", report, "-q"], check=True)
    return json.load(open(report))


def evaluate(args, scene, probes):
    out = probes + ".eval.json"
    subprocess.run([args.probebake, "evaluate", probes, os.path.join(ROOT, "scenes", scene + ".gltf"),
                    "--count", str(args.count), "--standing", str(args.standing),
                    "--samples", str(args.samples), "--sky", SKIES.get(scene, "0,0,0"), "--json", out], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.load(open(out))


def pct(v):
    return "%.2f%%" % (100 * v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_probebake_arg(ap)
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--count", type=int, default=256)
    ap.add_argument("--standing", type=int, default=128)
    ap.add_argument("--samples", type=int, default=4096)
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scene in args.scenes.split(","):
            off = os.path.join(tmp, scene + ".off.bin")
            on = os.path.join(tmp, scene + ".on.bin")
            auto = os.path.join(tmp, scene + ".auto.bin")
            r_off, r_on, r_auto = bake(args, scene, off, "off"), bake(args, scene, on, "on"), bake(args, scene, auto, "auto")
            e_off, e_on = evaluate(args, scene, off), evaluate(args, scene, on)
            f = r_auto.get("fit", {})
            t = f.get("target_round", {})
            row = {"scene": scene, "probes": r_off["probes"]["count"],
                   "bake_s_off": r_off["bake"]["total_seconds"], "bake_s_on": r_on["bake"]["total_seconds"],
                   "estimates": r_on["fit"]["estimates"], "misfit_ratio": r_on["fit"]["misfit_ratio"],
                   "auto_applied": f.get("applied", False),
                   "round_rms_before": t.get("rms_before", -1), "round_rms_after": t.get("rms_after", -1),
                   "round_p95_before": t.get("p95_before", -1), "round_p95_after": t.get("p95_after", -1)}
            for name, e in (("off", e_off), ("on", e_on)):
                row["rms_" + name] = e["rms"]
                row["interpolation_" + name] = e["split_rms"]["interpolation"]
                row["reference_noise_" + name] = e["split_rms"]["reference_noise"]
                row["free_p95_" + name] = e["bands"]["free_air"]["per_point_max"]["p95"]
                row["standing_p95_" + name] = e["bands"]["standing"]["per_point_max"]["p95"]
                row["max_" + name] = e["max"]
            rows.append(row)
            print(row, flush=True)
    write_csv(os.path.join(ROOT, "docs", "fit.csv"), rows)
    lines = [
        "# The fit of the probe values, measured",
        "",
        "Written by `scripts/fit_table.py` (%s). Each bundled scene at the default quality under the sky it is meant for, baked "
        "with `--fit off` and `--fit on` (the same probes and bakes), both files measured by "
        "`probebake evaluate` at the same %d free-air and %d standing points, %d paths each; "
        "\"auto\" is what `--fit auto` (the default) decided from its target round. The "
        "interpolation term includes the truth's own noise (reference noise, beside it). "
        "docs/accuracy.md \"Fitted probe values\" says what the fit is." % (
            machine(), args.count, args.standing, args.samples),
        "",
        "| scene | probes | bake s, off → on | RMS, off → on | interpolation (cut) | reference noise | "
        "free-air p95 | standing p95 | max | auto: round RMS, p95 as baked → fitted |",
        "|---|---:|---|---|---|---:|---|---|---|---|",
    ]
    for r in rows:
        cut = 1 - r["interpolation_on"] / r["interpolation_off"] if r["interpolation_off"] > 0 else 0
        auto = ("kept: %s → %s, %s → %s" if r["auto_applied"] else "off: %s → %s, %s → %s") % (
            pct(r["round_rms_before"]), pct(r["round_rms_after"]), pct(r["round_p95_before"]),
            pct(r["round_p95_after"])) if r["round_rms_before"] >= 0 else "no target round"
        lines.append("| %s | %d | %.2f → %.2f | %s → %s | %s → %s (%.0f%%) | %s | %s → %s | %s → %s | %s → %s | %s |" % (
            r["scene"], r["probes"], r["bake_s_off"], r["bake_s_on"], pct(r["rms_off"]), pct(r["rms_on"]),
            pct(r["interpolation_off"]), pct(r["interpolation_on"]), 100 * cut, pct(r["reference_noise_off"]),
            pct(r["free_p95_off"]), pct(r["free_p95_on"]), pct(r["standing_p95_off"]), pct(r["standing_p95_on"]),
            pct(r["max_off"]), pct(r["max_on"]), auto))
    write_page(os.path.join(ROOT, "docs", "fit.md"), lines)


if __name__ == "__main__":
    main()
