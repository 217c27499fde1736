# SPDX-License-Identifier: AGPL-3.0-or-later
"""Irradiance of a probe file, asked of probebake itself (`probebake sample --json`), so the
scripts never re-type the SH basis or the cosine lobe (formats/include/probebake/sh.h)."""
import json
import subprocess

AXES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


def axis_irradiance(probebake, probe_file, points, visibility=False):
    """For each point: {axis: [r, g, b]} in lux, the 6 axis normals' irradiance as an engine
    reconstructs it there: plain barycentric weights by default (at a probe's own position, that
    probe), or weighted by the file's depth maps as an engine with visibility reads it."""
    out = []
    for p in points:
        r = subprocess.run([probebake, "sample", probe_file, "--json"]
                           + ([] if visibility else ["--no-visibility"])
                           + ["--at", ",".join(repr(float(v)) for v in p)],
                           capture_output=True, text=True, check=True)
        e = json.loads(r.stdout)["irradiance"]
        out.append({axis: e[axis]["lux"] for axis in AXES})
    return out
