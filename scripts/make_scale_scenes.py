#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes the scale scenes (docs/scale.md "Scale") into a folder (default build/scale/): glTF 2.0 with
an external .bin, deterministic, generated rather than committed (the dense one is ~190 MB).

  rooms.gltf   an N x N grid of 4 x 3 x 4 m rooms (default 8 x 8, 32 x 32 m): 10 cm walls
               with a 1 x 2.2 m doorway to each neighbour, floor and ceiling slabs, a 1 x 1 m
               emissive ceiling panel and three boxes of varied albedo in every room.
  dense.gltf   a 40 x 8 x 40 m hall whose floor is one height field of unique triangles
               (default 2237^2 quads: 10,004,338 triangles, not instances), closed walls and
               ceiling, sixteen emissive ceiling panels.

Usage: scripts/make_scale_scenes.py [--out DIR] [--rooms N] [--dense-quads K]
"""
import argparse
import json
import os
import random

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


class Scene:
    """Triangles by material, written as one primitive per material (uint32 indices)."""

    def __init__(self):
        self.materials = []
        self.parts = {}  # material -> list of (positions float32 [n,3], indices uint32 [m])

    def material(self, name, albedo, emission=None):
        m = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": list(albedo) + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if emission is not None:
            m["emissiveFactor"] = [1.0, 1.0, 1.0]
            m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": emission}}
        self.materials.append(m)
        return len(self.materials) - 1

    def add(self, material, positions, indices):
        self.parts.setdefault(material, []).append(
            (np.asarray(positions, np.float32), np.asarray(indices, np.uint32)))

    def box(self, material, lo, hi):
        """A closed axis-aligned box, faces outward (counter-clockwise seen from outside)."""
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        p = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
             [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]
        q = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2)]
        idx = []
        for a, b, c, d in q:
            idx += [a, b, c, a, c, d]
        self.add(material, p, idx)

    def quad_down(self, material, x0, x1, z0, z1, y):
        """A horizontal quad facing -y (a ceiling light)."""
        self.add(material, [[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]], [0, 1, 2, 0, 2, 3])

    def write(self, folder, name):
        blob = bytearray()
        views, accessors, prims = [], [], []
        for mat in sorted(self.parts):
            pos_list, idx_list, base = [], [], 0
            for pos, idx in self.parts[mat]:
                pos_list.append(pos)
                idx_list.append(idx + base)
                base += len(pos)
            pos = np.concatenate(pos_list)
            idx = np.concatenate(idx_list).astype(np.uint32)
            for data, target in ((pos, 34962), (idx, 34963)):
                while len(blob) % 4:
                    blob.append(0)
                views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": data.nbytes,
                              "target": target})
                blob += data.tobytes()
            accessors.append({"bufferView": len(views) - 2, "componentType": 5126,
                              "count": int(len(pos)), "type": "VEC3",
                              "min": [float(v) for v in pos.min(axis=0)],
                              "max": [float(v) for v in pos.max(axis=0)]})
            accessors.append({"bufferView": len(views) - 1, "componentType": 5125,
                              "count": int(len(idx)), "type": "SCALAR"})
            prims.append({"attributes": {"POSITION": len(accessors) - 2},
                          "indices": len(accessors) - 1, "material": mat})
        gltf = {"asset": {"version": "2.0", "generator": "probebake scripts/make_scale_scenes.py"},
                "extensionsUsed": ["KHR_materials_emissive_strength"],
                "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": name, "mesh": 0}],
                "meshes": [{"name": name, "primitives": prims}], "materials": self.materials,
                "accessors": accessors, "bufferViews": views,
                "buffers": [{"byteLength": len(blob), "uri": name + ".bin"}]}
        with open(os.path.join(folder, name + ".bin"), "wb") as f:
            f.write(blob)
        with open(os.path.join(folder, name + ".gltf"), "w", newline="\n") as f:
            json.dump(gltf, f, indent=1)
            f.write("\n")
        tris = sum(len(i) for parts in self.parts.values() for _, i in parts) // 3
        print(f"wrote {os.path.join(folder, name + '.gltf')}: {tris} triangles")


def rooms(n):
    s = Scene()
    wall = s.material("wall", (0.7, 0.7, 0.68))
    floor = s.material("floor", (0.45, 0.4, 0.35))
    light = s.material("light", (0.0, 0.0, 0.0), emission=40.0)
    tints = [s.material(f"box{i}", c) for i, c in enumerate(
        [(0.8, 0.2, 0.2), (0.2, 0.7, 0.25), (0.2, 0.3, 0.8), (0.8, 0.75, 0.3), (0.6, 0.6, 0.6)])]
    size, height, t, door_w, door_h = 4.0, 3.0, 0.1, 1.0, 2.2
    extent = n * size
    s.box(floor, (0, -t, 0), (extent, 0, extent))
    s.box(wall, (0, height, 0), (extent, height + t, extent))
    # Walls along x (at z = k * size) and along z (at x = k * size); inner ones have doorways.
    for k in range(n + 1):
        for r in range(n):
            a, b = r * size, (r + 1) * size
            inner = 0 < k < n
            for along_x in (True, False):
                def span(lo, hi, y0=0.0, y1=height):
                    if along_x:
                        s.box(wall, (lo, y0, k * size - t / 2), (hi, y1, k * size + t / 2))
                    else:
                        s.box(wall, (k * size - t / 2, y0, lo), (k * size + t / 2, y1, hi))
                if not inner:
                    span(a, b)
                    continue
                mid = (a + b) / 2
                span(a, mid - door_w / 2)
                span(mid + door_w / 2, b)
                span(mid - door_w / 2, mid + door_w / 2, door_h, height)
    rng = random.Random(7)
    for i in range(n):
        for j in range(n):
            x0, z0 = i * size, j * size
            cx, cz = x0 + size / 2, z0 + size / 2
            s.quad_down(light, cx - 0.5, cx + 0.5, cz - 0.5, cz + 0.5, height - 0.01)
            for _ in range(3):
                w, d, h = rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.6)
                bx = rng.uniform(x0 + 0.3, x0 + size - 0.3 - w)
                bz = rng.uniform(z0 + 0.3, z0 + size - 0.3 - d)
                s.box(rng.choice(tints), (bx, 0, bz), (bx + w, h, bz + d))
    return s


def dense(k):
    s = Scene()
    wall = s.material("wall", (0.7, 0.7, 0.7))
    ground = s.material("ground", (0.5, 0.45, 0.4))
    light = s.material("light", (0.0, 0.0, 0.0), emission=60.0)
    size, height, t = 40.0, 8.0, 0.2
    xs = np.linspace(0.0, size, k + 1, dtype=np.float64)
    gx, gz = np.meshgrid(xs, xs, indexing="ij")
    gy = 0.08 * np.sin(gx * 3.1) * np.cos(gz * 2.3) + 0.05 * np.sin(gx * 0.7 + gz * 1.3)
    pos = np.stack([gx, gy, gz], axis=-1).reshape(-1, 3).astype(np.float32)
    a = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).reshape(-1).astype(np.uint32)
    b, c, d = a + 1, a + (k + 1), a + (k + 2)
    # Counter-clockwise seen from above (+y): (a, b, d) and (a, d, c), with x along i, z along j.
    idx = np.stack([a, b, d, a, d, c], axis=-1).reshape(-1)
    s.add(ground, pos, idx)
    s.box(wall, (-t, -1.0, -t), (0, height, size + t))
    s.box(wall, (size, -1.0, -t), (size + t, height, size + t))
    s.box(wall, (0, -1.0, -t), (size, height, 0))
    s.box(wall, (0, -1.0, size), (size, height, size + t))
    s.box(wall, (-t, height, -t), (size + t, height + t, size + t))
    for i in range(4):
        for j in range(4):
            cx, cz = (i + 0.5) * size / 4, (j + 0.5) * size / 4
            s.quad_down(light, cx - 1, cx + 1, cz - 1, cz + 1, height - 0.01)
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "build", "scale"))
    ap.add_argument("--rooms", type=int, default=8)
    ap.add_argument("--dense-quads", type=int, default=2237)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rooms(args.rooms).write(args.out, "rooms")
    dense(args.dense_quads).write(args.out, "dense")


if __name__ == "__main__":
    main()
