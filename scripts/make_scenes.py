#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes probebake's bundled test scenes into scenes/ (self-contained glTF 2.0, base64 buffers).

  cornell_box.gltf  Cornell box in metres: red/green side walls, white floor, ceiling and back
                    wall, two white blocks (one mesh instanced by two TRS nodes), an emissive
                    ceiling quad (KHR_materials_emissive_strength), open front, no sky.
  furnace_box.gltf  closed cube [-1,1]^3, inward faces, albedo 0.5, emission 1 cd/m^2,
                    double-sided: every probe inside sees radiance Le/(1-albedo) = 2 cd/m^2.
  open_sky.gltf     20 m ground plane (albedo 0.5) with three boxes, meant for --sky r,g,b.
  sunlit_object.gltf  a block and a low wall on an 8 m floor under a 40-degree sun (3 lux),
                    meant for --sky r,g,b: sharp shadow edges, the end-to-end reference scene.
  window_room.gltf  a closed 6 x 3 x 5 m room with a window, a table and a low sun (20 lux)
                    through the window, meant for --sky 1,1,1: a sharp sunlit floor patch.
  two_rooms.gltf    two closed 2 x 2 x 2 m rooms side by side, split by a 2 cm wall at x = 0;
                    only the left room (x < 0) has a ceiling light: the light-leak test.

Run from anywhere: scripts/make_scenes.py. Output is deterministic.
"""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(os.path.dirname(HERE), "scenes")


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


class Builder:
    def __init__(self):
        self.buf = bytearray()
        self.gltf = {
            "asset": {"version": "2.0", "generator": "probebake scripts/make_scenes.py"},
            "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [],
            "materials": [], "accessors": [], "bufferViews": [], "buffers": [],
        }

    def material(self, name, albedo, emission=None, strength=None, double_sided=False):
        m = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": list(albedo) + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if emission:
            m["emissiveFactor"] = list(emission)
        if strength is not None:
            m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
            used = self.gltf.setdefault("extensionsUsed", [])
            if "KHR_materials_emissive_strength" not in used:
                used.append("KHR_materials_emissive_strength")
        if double_sided:
            m["doubleSided"] = True
        self.gltf["materials"].append(m)
        return len(self.gltf["materials"]) - 1

    def _view(self, data, target):
        while len(self.buf) % 4:
            self.buf.append(0)
        off = len(self.buf)
        self.buf += data
        self.gltf["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": len(data),
                                         "target": target})
        return len(self.gltf["bufferViews"]) - 1

    def mesh(self, name, quads_by_material):
        """quads_by_material: [(material, [(corner0..3, outward_normal_wanted)])]."""
        prims = []
        for mat, quads in quads_by_material:
            pos, idx = [], []
            for corners, want in quads:
                a, b, c = corners[0], corners[1], corners[2]
                if dot(cross(sub(b, a), sub(c, a)), want) < 0:
                    corners = corners[::-1]  # counter-clockwise seen from the front side
                base = len(pos)
                pos += corners
                idx += [base, base + 1, base + 2, base, base + 2, base + 3]
            pdata = b"".join(struct.pack("<3f", *p) for p in pos)
            idata = b"".join(struct.pack("<H", i) for i in idx)
            pv = self._view(pdata, 34962)
            iv = self._view(idata, 34963)
            lo = [min(p[k] for p in pos) for k in range(3)]
            hi = [max(p[k] for p in pos) for k in range(3)]
            acc = self.gltf["accessors"]
            acc.append({"bufferView": pv, "componentType": 5126, "count": len(pos), "type": "VEC3",
                        "min": [float(struct.unpack("<f", struct.pack("<f", v))[0]) for v in lo],
                        "max": [float(struct.unpack("<f", struct.pack("<f", v))[0]) for v in hi]})
            acc.append({"bufferView": iv, "componentType": 5123, "count": len(idx), "type": "SCALAR"})
            prims.append({"attributes": {"POSITION": len(acc) - 2}, "indices": len(acc) - 1,
                          "material": mat})
        self.gltf["meshes"].append({"name": name, "primitives": prims})
        return len(self.gltf["meshes"]) - 1

    def node(self, name, mesh=None, **trs):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        n.update(trs)
        self.gltf["nodes"].append(n)
        self.gltf["scenes"][0]["nodes"].append(len(self.gltf["nodes"]) - 1)
        return len(self.gltf["nodes"]) - 1

    def write(self, filename):
        self.gltf["buffers"] = [{"byteLength": len(self.buf), "uri":
                                 "data:application/octet-stream;base64," +
                                 base64.b64encode(bytes(self.buf)).decode("ascii")}]
        path = os.path.join(OUT, filename)
        with open(path, "w", newline="\n") as f:
            json.dump(self.gltf, f, indent=1, sort_keys=False)
            f.write("\n")
        print("wrote", os.path.relpath(path))


def box_quads(lo, hi, inward):
    """Six faces of the axis-aligned box [lo, hi], normals pointing in or out."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    s = -1 if inward else 1
    return {
        "-x": ([[x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1]], [-s, 0, 0]),
        "+x": ([[x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0]], [s, 0, 0]),
        "-y": ([[x0, y0, z0], [x0, y0, z1], [x1, y0, z1], [x1, y0, z0]], [0, -s, 0]),
        "+y": ([[x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]], [0, s, 0]),
        "-z": ([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0]], [0, 0, -s]),
        "+z": ([[x0, y0, z1], [x0, y1, z1], [x1, y1, z1], [x1, y0, z1]], [0, 0, s]),
    }


def quat_y(degrees):
    h = math.radians(degrees) / 2
    return [0.0, math.sin(h), 0.0, math.cos(h)]


def cornell():
    b = Builder()
    white = b.material("white", (0.725, 0.71, 0.68))
    red = b.material("red", (0.63, 0.065, 0.05))
    green = b.material("green", (0.14, 0.45, 0.091))
    light = b.material("light", (0.78, 0.78, 0.78), emission=(1.0, 0.85, 0.6), strength=20.0)
    h = 0.275  # half width (m); the box is 0.55 m on a side, open towards +z
    room = box_quads([-h, 0.0, -h], [h, 2 * h, h], inward=True)
    walls = b.mesh("room", [
        (white, [room["-y"], room["+y"], room["-z"]]),
        (red, [room["-x"]]),
        (green, [room["+x"]]),
    ])
    b.node("room", walls)
    lh, lz = 0.065, 0.0525
    y = 2 * h - 0.001
    quad = box_quads([-lh, y, -lz], [lh, y, lz], inward=False)["-y"]
    b.node("ceiling_light", b.mesh("ceiling_light", [(light, [quad])]))
    cube = box_quads([-0.5, 0.0, -0.5], [0.5, 1.0, 0.5], inward=False)
    block = b.mesh("block", [(white, list(cube.values()))])
    b.node("short_block", block, translation=[0.09, 0.0, 0.07], rotation=quat_y(-17),
           scale=[0.165, 0.165, 0.165])
    b.node("tall_block", block, translation=[-0.09, 0.0, -0.08], rotation=quat_y(17),
           scale=[0.165, 0.33, 0.165])
    b.write("cornell_box.gltf")


def furnace():
    b = Builder()
    m = b.material("furnace", (0.5, 0.5, 0.5), emission=(1.0, 1.0, 1.0), double_sided=True)
    faces = box_quads([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], inward=True)
    b.node("furnace", b.mesh("furnace", [(m, list(faces.values()))]))
    b.write("furnace_box.gltf")


def open_sky():
    b = Builder()
    ground = b.material("ground", (0.5, 0.5, 0.5))
    grey = b.material("block", (0.6, 0.6, 0.6))
    plane = box_quads([-10.0, 0.0, -10.0], [10.0, 0.0, 10.0], inward=False)["+y"]
    b.node("ground", b.mesh("ground", [(ground, [plane])]))
    cube = box_quads([-0.5, 0.0, -0.5], [0.5, 1.0, 0.5], inward=False)
    block = b.mesh("block", [(grey, list(cube.values()))])
    for i, (x, z, s) in enumerate([(-3.0, -2.0, 2.0), (2.5, 1.0, 1.5), (0.0, 4.0, 3.0)]):
        b.node("block_%d" % i, block, translation=[x, 0.0, z], scale=[s, s, s])
    b.write("open_sky.gltf")


def two_rooms():
    b = Builder()
    white = b.material("white", (0.7, 0.7, 0.7))
    light = b.material("light", (0.7, 0.7, 0.7), emission=(1.0, 1.0, 1.0), strength=10.0)
    shell = box_quads([-2.0, 0.0, -1.0], [2.0, 2.0, 1.0], inward=True)
    wall = box_quads([-0.01, 0.0, -1.0], [0.01, 2.0, 1.0], inward=False)
    b.node("shell", b.mesh("shell", [(white, list(shell.values()))]))
    b.node("wall", b.mesh("wall", [(white, list(wall.values()))]))
    quad = box_quads([-1.3, 1.99, -0.3], [-0.7, 1.99, 0.3], inward=False)["-y"]
    b.node("light", b.mesh("light", [(light, [quad])]))
    b.write("two_rooms.gltf")


def point_light_room():
    """A 4 x 3 x 4 m room lit by one 150 cd point light, with a camera, an authored probe
    volume over the room (spacing 0.8 m) and two authored markers beside the block."""
    b = Builder()
    white = b.material("white", (0.75, 0.75, 0.75))
    blue = b.material("blue", (0.1, 0.2, 0.7))
    room = box_quads([-2.0, 0.0, -2.0], [2.0, 3.0, 2.0], inward=True)
    b.node("room", b.mesh("room", [(white, [room[k] for k in ("-y", "+y", "-z", "+z", "+x")]),
                                   (blue, [room["-x"]])]))
    cube = box_quads([-0.5, 0.0, -0.5], [0.5, 1.0, 0.5], inward=False)
    b.node("block", b.mesh("block", [(white, list(cube.values()))]),
           translation=[0.6, 0.0, -0.4], rotation=quat_y(30), scale=[0.8, 1.2, 0.8])
    g = b.gltf
    g.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    g["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1.0, 0.9, 0.8], "intensity": 150.0, "name": "bulb"}]}}
    n = b.node("bulb")
    g["nodes"][n]["translation"] = [-0.5, 2.6, 0.5]
    g["nodes"][n]["extensions"] = {"KHR_lights_punctual": {"light": 0}}
    g["cameras"] = [{"type": "perspective", "perspective": {
        "yfov": 1.1, "aspectRatio": 4 / 3, "znear": 0.05}}]
    c = b.node("camera")
    g["nodes"][c]["camera"] = 0
    g["nodes"][c]["translation"] = [0.0, 1.6, 1.95]
    g["nodes"][c]["rotation"] = [-0.1305262, 0.0, 0.0, 0.9914449]  # 15 degrees down
    v = b.node("probe_volume")
    g["nodes"][v].update({"translation": [0.0, 1.5, 0.0], "scale": [1.9, 1.4, 1.9],
                          "extras": {"probebake": {"volume": True, "spacing": 0.8}}})
    for name, at in (("probe_left", [-0.4, 0.6, -0.4]), ("probe_front", [0.6, 0.6, 0.5])):
        m = b.node(name)
        g["nodes"][m].update({"translation": at, "extras": {"probebake": {"probe": True}}})
    b.write("point_light_room.gltf")


def sunlit_object():
    """An 8 x 8 m floor (albedo 0.5) with a 1 x 1.6 x 1 m block turned 20 degrees and a low
    wall beside it, lit by a sun 40 degrees up (3 lux) and meant for --sky r,g,b: shadows
    with sharp edges on the floor and the wall, for the end-to-end reference."""
    b = Builder()
    ground = b.material("ground", (0.5, 0.5, 0.5))
    grey = b.material("block", (0.7, 0.65, 0.6))
    plane = box_quads([-4.0, 0.0, -4.0], [4.0, 0.0, 4.0], inward=False)["+y"]
    b.node("ground", b.mesh("ground", [(ground, [plane])]))
    cube = box_quads([-0.5, 0.0, -0.5], [0.5, 1.0, 0.5], inward=False)
    block = b.mesh("block", [(grey, list(cube.values()))])
    b.node("block", block, translation=[0.0, 0.0, 0.0], rotation=quat_y(20), scale=[1.0, 1.6, 1.0])
    b.node("wall", block, translation=[-1.8, 0.0, 0.5], scale=[0.2, 0.8, 2.5])
    add_sun(b, 3.0, 40.0, 30.0)
    b.write("sunlit_object.gltf")


def add_sun(b, lux, elevation, azimuth):
    """A directional light of `lux`, `elevation` degrees above the horizon: it travels along
    the node's -Z, turned down about X, then `azimuth` about Y, so it comes from above +z
    and falls towards -z (and -x for a positive azimuth)."""
    g = b.gltf
    g.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    g["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "directional", "color": [1.0, 0.95, 0.9], "intensity": lux, "name": "sun"}]}}
    el, az = math.radians(elevation) / 2, math.radians(azimuth) / 2
    qx = [-math.sin(el), 0.0, 0.0, math.cos(el)]
    qy = [0.0, math.sin(az), 0.0, math.cos(az)]
    q = [qy[3] * qx[0] + qy[0] * qx[3] + qy[1] * qx[2] - qy[2] * qx[1],
         qy[3] * qx[1] - qy[0] * qx[2] + qy[1] * qx[3] + qy[2] * qx[0],
         qy[3] * qx[2] + qy[0] * qx[1] - qy[1] * qx[0] + qy[2] * qx[3],
         qy[3] * qx[3] - qy[0] * qx[0] - qy[1] * qx[1] - qy[2] * qx[2]]
    n = b.node("sun")
    g["nodes"][n]["translation"] = [0.0, 5.0, 0.0]
    g["nodes"][n]["rotation"] = q
    g["nodes"][n]["extensions"] = {"KHR_lights_punctual": {"light": 0}}


def window_room():
    """A closed 6 x 3 x 5 m room (walls 0.75, floor 0.45, ceiling 0.8) with a 1.2 x 1.2 m
    window in its +z wall and a table (a 1 x 0.75 x 0.7 m block), lit by a sun 25 degrees up
    (20 lux) through the window and meant for --sky 1,1,1: a sunlit floor patch with hard
    edges, about 25 times brighter than the floor beside it, the brightest thing in the room."""
    b = Builder()
    wall = b.material("wall", (0.75, 0.75, 0.72))
    floor = b.material("floor", (0.5, 0.45, 0.4))
    ceiling = b.material("ceiling", (0.8, 0.8, 0.8))
    wood = b.material("table", (0.6, 0.5, 0.4))
    room = box_quads([-3.0, 0.0, -2.5], [3.0, 3.0, 2.5], inward=True)
    # The +z wall (normal -z inside) around the window x in [-0.6, 0.6], y in [0.9, 2.1].
    z = 2.5
    def wall_quad(x0, x1, y0, y1):
        return ([[x0, y0, z], [x0, y1, z], [x1, y1, z], [x1, y0, z]], [0, 0, -1])
    window_wall = [wall_quad(-3.0, 3.0, 0.0, 0.9), wall_quad(-3.0, 3.0, 2.1, 3.0),
                   wall_quad(-3.0, -0.6, 0.9, 2.1), wall_quad(0.6, 3.0, 0.9, 2.1)]
    b.node("room", b.mesh("room", [
        (wall, [room["-x"], room["+x"], room["-z"]] + window_wall),
        (floor, [room["-y"]]), (ceiling, [room["+y"]])]))
    table = box_quads([1.3, 0.0, -1.35], [2.3, 0.75, -0.65], inward=False)
    b.node("table", b.mesh("table", [(wood, list(table.values()))]))
    add_sun(b, 20.0, 25.0, 15.0)
    b.write("window_room.gltf")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    cornell()
    furnace()
    open_sky()
    two_rooms()
    point_light_room()
    sunlit_object()
    window_room()
