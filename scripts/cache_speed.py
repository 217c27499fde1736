#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes docs/radiance_cache_speed.md: what the radiance cache saves at the default noise
target, and what auto's bias check found, on the bundled scenes and (when the team's shared
folder is beside the repository) the shared zdm2 and PCCM room.

  scripts/cache_speed.py [--probebake BIN] [--baseline BIN] [--out docs/radiance_cache_speed.md]

Each scene is baked at the default placement and noise target without target rounds
(`--target-error 0`, so both methods bake the same probes), once with `--radiance-cache auto`
and once with `off`, in one run on this machine: the bake's own seconds (cache build and check
included) and rays from `--report`. `--baseline` bakes auto with a second binary as well (an
earlier build), for the change's cost.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from chart_util import add_probebake_arg, machine, write_page

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SHARED = os.path.join(ROOT, "..", "shared", "scenes")
SCENES = [
    ("cornell_box", os.path.join(ROOT, "scenes", "cornell_box.gltf"), "0,0,0"),
    ("two_rooms", os.path.join(ROOT, "scenes", "two_rooms.gltf"), "0,0,0"),
    ("point_light_room", os.path.join(ROOT, "scenes", "point_light_room.gltf"), "0,0,0"),
    ("window_room", os.path.join(ROOT, "scenes", "window_room.gltf"), "1,1,1"),
    ("zdm2 (shared)", os.path.join(SHARED, "zdm2-multiroom-godot", "zdm2.glb"), "1,1,1"),
    ("PCCM room (shared)", os.path.join(SHARED, "pccm-room-pointlight-bevy", "PCCMExample.glb"), "0,0,0"),
]


def bake(pb, scene, sky, mode, tmp):
    report = os.path.join(tmp, "r.json")
    cmd = [pb, "-q", scene, "--sky", sky, "--target-error", "0", "--radiance-cache", mode,
           "-o", os.path.join(tmp, "p.bin"), "--report", report]
    subprocess.run(cmd, check=True)
    j = json.load(open(report))
    b = j["bake"]
    return {"seconds": b["seconds"], "rays": b["rays"], "probes": j["probes"]["count"],
            "mode": b.get("radiance_cache", {}).get("mode", "off"),
            "check": b.get("radiance_cache_check")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_probebake_arg(ap)
    ap.add_argument("--baseline", default=None, help="an earlier probebake, baked with auto too")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "radiance_cache_speed.md"))
    a = ap.parse_args()
    lines = [
        "# Radiance cache: speed at the default noise target, and auto's bias check",
        "",
        "Written by `scripts/cache_speed.py`%s. Default placement and noise target, no target "
        "rounds (`--target-error 0`), one run; seconds are the bake's own (cache build and "
        "check included). Check: 8 probes at equal paths through the cache and with full "
        "paths, their mean relative irradiance difference +- its standard error." %
        (" --baseline BIN" if a.baseline else ""),
        "",
        "Machine: " + machine() + ".",
        "",
        "| scene | probes | auto: mode, s | off: s | off / auto | bias check |" +
        (" baseline auto: s |" if a.baseline else ""),
        "|---|---:|---|---:|---:|---|" + ("---:|" if a.baseline else ""),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene, sky in SCENES:
            if not os.path.exists(scene):
                print("%s: skipped, %s is absent" % (name, scene), file=sys.stderr)
                continue
            auto = bake(a.probebake, scene, sky, "auto", tmp)
            off = bake(a.probebake, scene, sky, "off", tmp)
            c = auto["check"]
            check = ("%+.2f%% +- %.2f%% at %d paths, %s" % (100 * c["difference"], 100 * c["standard_error"],
                                                           c["paths"], "kept" if c["kept"] else "turned off")
                     if c else "-")
            row = "| %s | %d | %s, %.2f | %.2f | %.2f | %s |" % (
                name, auto["probes"], auto["mode"], auto["seconds"], off["seconds"],
                off["seconds"] / auto["seconds"], check)
            if a.baseline:
                row += " %.2f |" % bake(a.baseline, scene, sky, "auto", tmp)["seconds"]
            lines.append(row)
            print(row, file=sys.stderr)
    write_page(a.out, lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
