#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Bakes the Cycles reference scenes at the reference probe positions and compares irradiance.

The reference (the team's shared/reference folder, not part of this repository) holds Blender
Cycles panoramas projected onto probebake's SH basis. For every reference probe this bakes the
same scene at the same position with the same constant background, reconstructs E(n) from our
L2 SH for n = +-X, +-Y, +-Z, and compares with the reference's `irradiance_6dir_from_sh`.

  scripts/compare_reference.py [--reference DIR] [--probebake BIN] [--samples N]
        [--csv OUT.csv] [extra probebake args...]

Error per probe and axis: |E_ours - E_ref| / E_ref,max(probe) per channel, where
E_ref,max(probe) is the probe's largest reference irradiance (so a dark axis does not turn a
tiny absolute error into a huge relative one); also reported: the plain per-axis relative error
where E_ref > 5% of the probe's maximum. The CSV (--csv) has every probe, axis and channel. Exit 0 (a report), or 1 over --fail-rms or
--fail-max or when no case ran; 77 when neither the reference folder nor an own reference is there.
"""
import argparse
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile

from chart_util import add_reference_args, reference_missing, write_csv
from probe_irradiance import axis_irradiance

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
AXES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


def cases(reference):
    """(scene, probes file, reference json, background) per reference file."""
    out = {}
    summary = json.load(open(os.path.join(reference, "validation", "summary.json")))
    for c in summary["cases"]:
        args = shlex.split(c["command"])
        rest = args[args.index("--") + 1:]
        scene, probes, result = rest[0], rest[1], rest[2]
        bg = "0"
        if "--background" in rest:
            bg = rest[rest.index("--background") + 1]
        if not result.endswith(".json"):  # a placeholder in the command: the file is named by case
            result = "validation/%s.json" % c["case"]
            if not os.path.exists(os.path.join(reference, result)):
                continue
        if "--cull-single-sided" in rest:
            continue
        out[result] = (scene, probes, result, bg, c["case"])
    res = json.load(open(os.path.join(reference, "results", "cornell_cycles_reference.json")))
    out["results/cornell_cycles_reference.json"] = (
        res["scene"], res["probes_file"], "results/cornell_cycles_reference.json", "0", "cornell")
    return list(out.values())


def own_cases():
    """The references this repository made with the same Cycles tool (tests/reference/
    NAME.cycles.json; the scene named relative to the repository, in scenes/ or in the team's
    shared folder beside it, skipped when absent): absolute paths, so they need no reference
    folder."""
    out = []
    folder = os.path.join(ROOT, "tests", "reference")
    for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        if not name.endswith(".cycles.json"):
            continue
        ref = json.load(open(os.path.join(folder, name)))
        case = name[:-len(".cycles.json")]
        if not ref.get("complete"):
            print("%s: skipped, the reference is incomplete (still rendering?)" % case, file=sys.stderr)
            continue
        scene = os.path.normpath(os.path.join(ROOT, ref["scene"]))
        if not os.path.exists(scene):
            print("%s: skipped, its scene %s is absent" % (case, ref["scene"]), file=sys.stderr)
            continue
        out.append((scene,
                    os.path.join(folder, case + ".probes.json"), os.path.join(folder, name),
                    ",".join(str(v) for v in ref.get(
                        "background", ref["cycles_settings"]["world_background_radiance"])), case))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_reference_args(ap)
    ap.add_argument("--samples", type=int, default=None, help="default: probebake's default")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--exact", action="store_true",
                    help="compare with Cycles' irradiance_6dir_exact (the true, not band-limited "
                         "irradiance) instead of its L2 projection: what the file's full encoding "
                         "(L2 plus the bands 4 and 6 it stores) reaches")
    ap.add_argument("--end-to-end", action="store_true",
                    help="bake each scene without its reference positions (placement as the "
                         "options say, the default grid unless given) and read the file at the "
                         "reference points as an engine does (interpolated, with visibility), "
                         "against Cycles' exact irradiance there: the end-to-end error at points "
                         "the baker was not given (implies --exact)")
    ap.add_argument("--only", default=None, help="only the cases whose name contains this")
    ap.add_argument("--fail-rms", type=float, default=None,
                    help="exit 1 when a case's RMS err/max exceeds this (a fraction: 0.02)")
    ap.add_argument("--fail-max", type=float, default=None,
                    help="exit 1 when a case's max err/max exceeds this (a fraction: 0.06)")
    ap.add_argument("extra", nargs="*", help="extra probebake arguments (after --)")
    a = ap.parse_args()
    own = own_cases()
    if not own and reference_missing(a):
        return 77
    if a.end_to_end:
        a.exact = True
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        shared = cases(a.reference) if os.path.isdir(a.reference) else []
        for scene, probes, result, bg, case in shared + own:
            if a.only and a.only not in case:
                continue
            ref = json.load(open(os.path.join(a.reference, result)))
            out = os.path.join(tmp, "p.bin")
            cmd = [a.probebake, "-q", os.path.join(a.reference, scene), "-o", out,
                   "--sky", bg if "," in bg else ",".join([bg] * 3)] + a.extra
            if not a.end_to_end:
                cmd += ["--positions", os.path.join(a.reference, probes)]
            if a.samples:
                cmd += ["--samples", str(a.samples)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                print("%s: probebake failed (%d): %s" % (case, r.returncode, r.stderr.strip()))
                continue
            info = json.loads(subprocess.run([a.probebake, "info", "--json", "--probes", out],
                                             capture_output=True, text=True, check=True).stdout)
            if a.end_to_end:
                points = [p.get("position_gltf", p.get("position")) for p in ref["probes"]]
                ours_e = axis_irradiance(a.probebake, out, points, visibility=True)
                ours_probes = [{"irradiance_error": float("nan")}] * len(points)
                print("%s: %d probes" % (case, len(info["probes"])), file=sys.stderr)
            else:
                ours_probes = info["probes"]
                ours_e = axis_irradiance(a.probebake, out, [p["position"] for p in ours_probes])
            for ours, e_axes, theirs in zip(ours_probes, ours_e, ref["probes"]):
                key = "irradiance_6dir_exact" if a.exact else "irradiance_6dir_from_sh"
                ref_e = theirs[key]
                emax = max(max(v) for v in ref_e.values())
                for axis in AXES:
                    e = e_axes[axis]
                    for ch in range(3):
                        rv = ref_e[axis][ch]
                        rows.append({
                            "case": case, "probe": theirs["name"], "axis": axis, "channel": "RGB"[ch],
                            "ours": e[ch], "reference": rv,
                            "reference_stderr": theirs[key + "_stderr"][axis][ch],
                            "err_over_max": (e[ch] - rv) / emax if emax > 0 else 0.0,
                            "rel_err": (e[ch] - rv) / rv if rv > 0.05 * emax else float("nan"),
                            "our_rel_stderr": ours["irradiance_error"],
                        })
    if a.csv:
        write_csv(a.csv, rows)
    print("| case | probes | RMS err/max | max err/max | RMS rel err (E > 5% max) |")
    print("|---|---:|---:|---:|---:|")
    by = {}
    for r in rows:
        by.setdefault(r["case"], []).append(r)
    # Single-sided back faces: Cycles (default) shades and emits from them, probebake treats a
    # single-sided face as emitting from its front only (docs/scenes_and_placement.md "Conventions"), so that case
    # measures the convention, not the estimator.
    same_convention = [r for r in rows if "single_sided" not in r["case"]]
    failed = []
    for case, rs in list(by.items()) + [("ALL", rows), ("ALL but single-sided", same_convention)]:
        em = [r["err_over_max"] for r in rs]
        rel = [r["rel_err"] for r in rs if not math.isnan(r["rel_err"])]
        probes = len({(r["case"], r["probe"]) for r in rs})
        rms, worst = math.sqrt(sum(x * x for x in em) / len(em)), max(abs(x) for x in em)
        print("| %s | %d | %.3f%% | %.3f%% | %.3f%% |" % (
            case, probes, 100 * rms, 100 * worst,
            100 * math.sqrt(sum(x * x for x in rel) / max(1, len(rel)))))
        over = (a.fail_rms is not None and rms > a.fail_rms) or (a.fail_max is not None and worst > a.fail_max)
        if over and "single_sided" not in case and case != "ALL":  # the convention, not a failure
            failed.append(case)
    if failed:
        print("FAIL: over --fail-rms %s / --fail-max %s: %s" % (a.fail_rms, a.fail_max, ", ".join(failed)))
        return 1
    if not rows:
        print("no case ran")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
