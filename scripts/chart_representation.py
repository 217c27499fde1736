#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Representation error against bytes per probe, with the automatic SH order marked (README
"Per-probe SH order").

  scripts/chart_representation.py [--reference DIR] [--probebake BIN] [--samples N]
        [--out docs/representation]

For every same-convention case of the shared reference (the team's shared/reference folder, not
part of this repository; exit 77 without it) this bakes the reference points themselves with N
paths (default 65536, so noise is well below the encodings' error) twice with the same seed:
`--sh-order 6` (every band) and `--sh-order auto` (the order the bake chooses per probe). Each
encoding is then read back with the Python reader (formats/python) at the 6 axis normals and
compared with Cycles' exact irradiance there (`irradiance_6dir_exact`): per axis and channel
|E - E_Cycles| / the point's largest E_Cycles, RMS and max over every point.

Encodings and their float32 bytes per probe (RGB): L0 12, L1 48, L2 108 (SHR0), L2 + band 4
216, L2 + bands 4 and 6 372 (SHX0 adds 108 and 264), each alone and with the probe's exact
punctual lobes (chunk PNC0: 24 bytes a light it sees, 4 of index). "auto" reads each probe at
the order the bake marked, with its lobes (orders 0 and 1 with the bands above dropped, as an
engine that stores them would) and counts its bytes at that order; "auto (file)" is what
probebake's reader shows from the same file (orders 0 and 1 keep SHR0's band 2) at its file
bytes. Writes OUT.csv and OUT.png.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from chart_util import ROOT, add_reference_args, pyplot, reference_missing, save_chart, write_csv
from compare_reference import cases

sys.path.insert(0, os.path.join(ROOT, "formats", "python"))
import probebake_reader as pr  # noqa: E402

AXES = {"+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "-Y": (0, -1, 0), "+Z": (0, 0, 1),
        "-Z": (0, 0, -1)}
BYTES = {0: 12, 1: 48, 2: 108, 4: 216, 6: 372}
BANDS = {0: 1, 1: 4, 2: 9}  # L2 coefficients kept at orders 0, 1, 2
HIGH = {4: 9, 6: 22}        # band 4/6 coefficients kept at orders 4, 6


def encoded(f, probe, order, lobes, keep_l2=False):
    """E at the 6 axes of a probe read at `order` (bands above it dropped), plus (lobes) the
    exact punctual lobes' residual over the bands read."""
    sh = f.sh[probe].astype(np.float64).copy()
    if not keep_l2:
        sh[BANDS.get(order, 9):] = 0
    high = None
    if f.sh_high is not None and order in HIGH:
        high = f.sh_high[probe].astype(np.float64).copy()
        high[HIGH[order]:] = 0
    own = [] if not lobes or f.lobes is None else f.lobes[f.lobe_begin[probe]:f.lobe_begin[probe + 1]]
    read = max(order, 2) if keep_l2 else order
    return {a: pr.irradiance_from_sh(sh, high, np.array(n, np.float64)) +
            sum((pr.lobe_residual(l, read, n) for l in own), np.zeros(3)) for a, n in AXES.items()}


def lobe_bytes(f, probe):
    """PNC0 bytes of one probe: its lobes and its index entry."""
    return 0 if f.lobes is None else 4 + 24 * int(f.lobe_begin[probe + 1] - f.lobe_begin[probe])


def bake(a, scene, probes, bg, order, out):
    cmd = [a.probebake, "-q", os.path.join(a.reference, scene), "-o", out, "--positions",
           os.path.join(a.reference, probes), "--sky", ",".join([bg] * 3), "--samples",
           str(a.samples), "--sh-order", order]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s: probebake failed (%d): %s" % (scene, r.returncode, r.stderr.strip()))
    return pr.read_probe_file(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_reference_args(ap)
    ap.add_argument("--samples", type=int, default=65536)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "representation"))
    a = ap.parse_args()
    if reference_missing(a):
        return 77
    errs = {}    # encoding -> list of err/max
    nbytes = {}  # encoding -> list of bytes per probe
    picks = {o: 0 for o in BYTES}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scene, probes, result, bg, case in cases(a.reference):
            if "single_sided" in case:  # a convention difference, not an encoding one
                continue
            ref = json.load(open(os.path.join(a.reference, result)))["probes"]
            full = bake(a, scene, probes, bg, "6", os.path.join(tmp, "full.bin"))
            auto = bake(a, scene, probes, bg, "auto", os.path.join(tmp, "auto.bin"))
            for i, theirs in enumerate(ref):
                exact = theirs["irradiance_6dir_exact"]
                emax = max(max(v) for v in exact.values())
                order = 2 if auto.sh_order is None else int(auto.sh_order[i])
                picks[order] += 1
                reads = {}
                for o in BYTES:
                    name = "L%d" % o if o < 4 else "L2 + band 4" if o == 4 else "L2 + bands 4, 6"
                    reads[name] = (encoded(full, i, o, False), BYTES[o])
                    reads[name + " + punctual"] = (encoded(full, i, o, True), BYTES[o] + lobe_bytes(full, i))
                extra = lobe_bytes(full, i)
                reads["auto"] = (encoded(full, i, order, True), BYTES[order] + extra)
                reads["auto (file)"] = (encoded(full, i, order, True, keep_l2=True),
                                        BYTES[max(order, 2)] + extra)
                for name, (e, b) in reads.items():
                    d = [(e[ax][c] - exact[ax][c]) / emax if emax > 0 else 0.0
                         for ax in AXES for c in range(3)]
                    errs.setdefault(name, []).extend(d)
                    nbytes.setdefault(name, []).append(b)
                    rows.append({"case": case, "probe": theirs["name"], "encoding": name,
                                 "bytes": b, "rms_err_over_max": math.sqrt(sum(x * x for x in d) / len(d)),
                                 "max_err_over_max": max(abs(x) for x in d)})
    write_csv(a.out + ".csv", rows)
    print("| encoding | bytes per probe | RMS err/max | max err/max |")
    print("|---|---:|---:|---:|")
    summary = {}
    for name, d in errs.items():
        rms = math.sqrt(sum(x * x for x in d) / len(d))
        b = sum(nbytes[name]) / len(nbytes[name])
        summary[name] = (b, rms)
        print("| %s | %.0f | %.3f%% | %.3f%% |" % (name, b, 100 * rms, 100 * max(abs(x) for x in d)))
    print("auto picked: " + ", ".join("order %d: %d" % (o, n) for o, n in picks.items()))
    plt = pyplot()
    if plt is None:
        print("no matplotlib: wrote %s.csv only" % a.out)
        return 0
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    fixed = [n for n in summary if not n.startswith("auto") and "punctual" not in n]
    ax.plot([summary[n][0] for n in fixed], [100 * summary[n][1] for n in fixed], "o-",
            label="one order for every probe, SH only")
    lobed = [n for n in summary if "punctual" in n]
    ax.plot([summary[n][0] for n in lobed], [100 * summary[n][1] for n in lobed], "s--",
            label="one order + exact punctual lobes (PNC0)")
    for n in fixed:
        ax.annotate(n, (summary[n][0], 100 * summary[n][1]), fontsize=7, xytext=(4, 4),
                    textcoords="offset points")
    ax.plot([summary["auto"][0]], [100 * summary["auto"][1]], "r*", markersize=14,
            label="automatic order (engine storing it)")
    ax.plot([summary["auto (file)"][0]], [100 * summary["auto (file)"][1]], "kx", markersize=10,
            label="automatic order (probebake's file)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("bytes per probe: SH (float32 RGB) + punctual lobes")
    ax.set_ylabel("RMS |E - E_Cycles,exact| / peak, 6 axes (%)")
    ax.set_title("Representation error at %d reference points (%d paths)" %
                 (sum(picks.values()), a.samples), fontsize=9)
    save_chart(fig, [ax], a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
