# SPDX-License-Identifier: MIT
"""Reader and run-time interpolation of probebake's probes.bin (formats/SPEC.md), numpy only.

    from probebake_reader import read_probe_file, Interpolator
    f = read_probe_file("probes.bin")         # ProbeFile: every chunk, checksums verified
    e = Interpolator(f).irradiance([0, 1, 0], [0, 1, 0])   # lux, RGB, at a point and normal

Written from SPEC.md alone; tests/python_reader_test.sh checks it against `probebake info
--json --probes` and `probebake sample --json`.
"""
import math
import struct
import sys

import numpy as np

MAGIC = b"\x89PRB\r\n\x1a\n"
CONVENTIONS = bytes([1, 2, 1, 1, 1, 1, 1])  # header bytes 24..30 (SPEC §2)
KNOWN = {b"POS0", b"SHR0", b"SHH0", b"PST0", b"CEL0", b"HUL0", b"VIS0", b"VIS1", b"SHX0", b"SHN0", b"PNC0",
         b"PNL0", b"PSM0", b"META"}
A_L2 = np.array([math.pi] + [2 * math.pi / 3] * 3 + [math.pi / 4] * 5)
A4, A6 = -math.pi / 24, math.pi / 64
A_L2_BANDS = (math.pi, 2 * math.pi / 3, math.pi / 4)
INSIDE_TOLERANCE = 1e-9


class ProbeFileError(ValueError):
    pass


def _crc32c_table():
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_CRC_TABLE = _crc32c_table()


def crc32c(data):
    c = 0xFFFFFFFF
    t = _CRC_TABLE
    for b in data:
        c = t[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def _align16(n):
    return (n + 15) // 16 * 16


class ProbeFile:
    """Decoded file. Arrays are numpy float32/uint32/int32 as stored."""

    def __init__(self):
        self.version = (1, 0)
        self.window = 0
        self.positions = None    # (N, 3) float32
        self.sh = None           # (N, 9, 3) float32, radiance SH, ACN, [probe, k, channel]
        self.sh_half = False
        self.flags = self.samples = self.irradiance_error = self.offset = self.window_s = None
        self.dimension = 3
        self.cells = None        # (M, 4) uint32
        self.neighbours = None   # (M, 4) int32
        self.hull = None         # dict: vertices (H,3), neighbours (H,3), inner (H,), normals (N,3)
        self.visibility_resolution = 0
        self.moments = None      # (M, R, R, 2): mean and mean square of each stored map
        self.map_of = None       # (N,) uint32 map of each probe (0xFFFFFFFF: none), VIS1 only
        self.sh_order = None     # (N,) uint8, or None for an all-L2 file
        self.sh_high = None      # (N, 22, 3) float32: band 4 (9) then band 6 (13)
        self.lobe_begin = None   # (N + 1,) uint32: probe i's lobes are [begin[i], begin[i + 1])
        self.lobes = None        # (T, 6) float32: direction x, y, z, then illuminance R, G, B
        self.sources = None      # PNL0: (type, position, intensity, direction, cos_inner, cos_outer, range)
        self.lobe_source = None  # (T,) uint32: each lobe's light in sources, or 0xFFFFFFFF
        self.shadow_maps = None  # PSM0: {light: (origin, u, v, direction, depth (H, W))}
        self.metadata = ""
        self.skipped = []


def read_probe_file(path, verify=True):
    with open(path, "rb") as fh:
        data = fh.read()
    return decode(data, verify)


def decode(data, verify=True):
    def fail(msg):
        raise ProbeFileError(msg)

    size = len(data)
    if size < 64:
        fail("header: file is %d bytes, a header needs 64" % size)
    if data[:8] != MAGIC:
        fail("header offset 0: not a probes.bin file")
    major, minor, header_size, chunk_count, n = struct.unpack_from("<HHIII", data, 8)
    if major != 1:
        fail("header offset 8: version %d.%d is not readable (reads 1.x)" % (major, minor))
    if header_size < 64 or header_size % 4 or header_size > size:
        fail("header offset 12: header size %d invalid" % header_size)
    if verify and crc32c(data[:header_size - 4]) != struct.unpack_from("<I", data, header_size - 4)[0]:
        fail("header: checksum mismatch")
    if data[24:31] != CONVENTIONS:
        fail("header offset 24: conventions %s are not v1's" % list(data[24:31]))
    if data[31] > 1:
        fail("header offset 31: unknown SH window %d" % data[31])
    f = ProbeFile()
    f.version = (major, minor)
    f.window = data[31]
    table = header_size
    if chunk_count > (size - header_size) // 32:
        fail("header offset 16: chunk count %d exceeds the file" % chunk_count)
    table_end = table + 32 * chunk_count
    if verify and crc32c(data[table:table_end]) != struct.unpack_from("<I", data, 36)[0]:
        fail("chunk table: checksum mismatch")
    cursor = table_end
    chunks = {}
    for i in range(chunk_count):
        if any(data[cursor:min(_align16(cursor), size)]):
            fail("offset %d: non-zero padding" % cursor)
        cursor = _align16(cursor)
        ctype = data[table + 32 * i: table + 32 * i + 4]
        flags, offset, length, crc, reserved = struct.unpack_from("<IQQII", data, table + 32 * i + 4)
        where = "chunk %s (table entry %d)" % (ctype.decode("latin-1"), i)
        if reserved:
            fail(where + ": reserved field is not zero")
        if offset != cursor:
            fail(where + ": offset %d, expected %d" % (offset, cursor))
        if offset + length > size:
            fail(where + ": runs past the end of the file")
        if verify and crc32c(data[offset:offset + length]) != crc:
            fail(where + ": checksum mismatch")
        cursor = offset + length
        if ctype not in KNOWN:
            if flags & 1:
                fail(where + ": unknown chunk is marked required")
            f.skipped.append(ctype.decode("latin-1"))
            continue
        if ctype in chunks:
            fail(where + ": appears twice")
        chunks[ctype] = (offset, length)
    if any(data[cursor:min(_align16(cursor), size)]):
        fail("offset %d: non-zero padding" % cursor)
    if _align16(cursor) != size:
        fail("file is %d bytes but its chunks end at %d" % (size, _align16(cursor)))

    def body(ctype, expected=None):
        if ctype not in chunks:
            fail("chunk %s: missing" % ctype.decode())
        offset, length = chunks[ctype]
        if expected is not None and length != expected:
            fail("chunk %s: length %d, expected %d" % (ctype.decode(), length, expected))
        return data[offset:offset + length]

    def finite(a, what):
        if not np.all(np.isfinite(a)):
            fail(what + ": not finite")
        return a

    f.positions = finite(np.frombuffer(body(b"POS0", 12 * n), "<f4").reshape(n, 3), "POS0")
    if b"SHR0" in chunks and b"SHH0" in chunks:
        fail("chunks SHR0 and SHH0: both present")
    f.sh_half = b"SHH0" in chunks
    if f.sh_half:
        f.sh = np.frombuffer(body(b"SHH0", 54 * n), "<f2").astype(np.float32).reshape(n, 9, 3)
    else:
        f.sh = np.frombuffer(body(b"SHR0", 108 * n), "<f4").reshape(n, 9, 3)
    finite(f.sh, "SH")
    st = body(b"PST0", 32 * n)
    u = np.frombuffer(st, "<u4").reshape(n, 8)
    fl = np.frombuffer(st, "<f4").reshape(n, 8)
    f.flags, f.samples = u[:, 0], u[:, 1]
    f.irradiance_error, f.offset, f.window_s = fl[:, 2], fl[:, 3:6], fl[:, 6]
    if np.any(f.flags & ~np.uint32(3)) or np.any(u[:, 7]) or np.any(~np.isfinite(fl[:, 2:7])):
        fail("chunk PST0: invalid statistics")

    cel = body(b"CEL0")
    if len(cel) < 8:
        fail("chunk CEL0: shorter than 8 bytes")
    dim, m = struct.unpack_from("<II", cel, 0)
    if dim > 3 or len(cel) != 8 + 32 * m:
        fail("chunk CEL0: dimension %d, %d cells, length %d" % (dim, m, len(cel)))
    f.dimension = dim
    f.cells = np.frombuffer(cel, "<u4", 4 * m, 8).reshape(m, 4)
    f.neighbours = np.frombuffer(cel, "<i4", 4 * m, 8 + 16 * m).reshape(m, 4)
    used = f.cells[:, :dim + 1]
    if m and (np.any(used >= n) or np.any(f.cells[:, dim + 1:] != 0xFFFFFFFF) or
              np.any(f.neighbours[:, dim + 1:] != -1) or np.any(f.neighbours < -1) or
              np.any(f.neighbours >= m)):
        fail("chunk CEL0: vertex or neighbour out of range")
    if m and dim == 3:  # positively oriented, in double from the stored positions
        p = f.positions.astype(np.float64)
        a = p[used[:, 0]]
        vol = np.einsum("ij,ij->i", p[used[:, 1]] - a, np.cross(p[used[:, 2]] - a, p[used[:, 3]] - a))
        if np.any(~(vol > 0)):
            fail("chunk CEL0: cell %d is not positively oriented" % int(np.argmax(~(vol > 0))))
    if m and dim > 0:  # a neighbour holds the facet (the cell's vertices but slot j), names it back once
        nbs = f.neighbours[:, :dim + 1]
        cs, js = np.nonzero(nbs >= 0)
        nb = nbs[cs, js]
        eq = used[cs][:, :, None] == used[nb][:, None, :]           # (K, dim+1, dim+1)
        eq[np.arange(len(cs)), js, :] = False                        # slot j is not on the facet
        shared = eq.sum(axis=(1, 2))
        back = (nbs[nb] == cs[:, None]).sum(axis=1)
        bad = (nb == cs) | (shared != dim) | (back != 1)
        if np.any(bad):
            k = int(np.argmax(bad))
            fail("chunk CEL0: cell %d neighbour %d is cell %d, which does not share that facet" %
                 (int(cs[k]), int(js[k]), int(nb[k])))

    if b"HUL0" in chunks:
        hul = body(b"HUL0")
        (h,) = struct.unpack_from("<I", hul, 0)
        if len(hul) != 4 + 28 * h + 12 * n or (h and dim != 3):
            fail("chunk HUL0: length %d for %d outer cells" % (len(hul), h))
        f.hull = {
            "vertices": np.frombuffer(hul, "<u4", 3 * h, 4).reshape(h, 3),
            "neighbours": np.frombuffer(hul, "<i4", 3 * h, 4 + 12 * h).reshape(h, 3),
            "inner": np.frombuffer(hul, "<i4", h, 4 + 24 * h),
            "normals": finite(np.frombuffer(hul, "<f4", 3 * n, 4 + 28 * h).reshape(n, 3), "HUL0"),
        }
    if b"VIS0" in chunks:
        vis = body(b"VIS0")
        (r,) = struct.unpack_from("<I", vis, 0)
        if not 1 <= r <= 64 or len(vis) != 4 + 8 * n * r * r:
            fail("chunk VIS0: resolution %d, length %d" % (r, len(vis)))
        f.visibility_resolution = r
        f.moments = np.frombuffer(vis, "<f4", 2 * n * r * r, 4).reshape(n, r, r, 2)
        if np.any(~np.isfinite(f.moments)) or np.any(f.moments < 0):
            fail("chunk VIS0: a moment is negative or not finite")
    if b"VIS1" in chunks:
        if b"VIS0" in chunks:
            fail("chunks VIS0 and VIS1: both present, expected one")
        vis = body(b"VIS1")
        if len(vis) < 12:
            fail("chunk VIS1: shorter than its 12-byte head")
        r, scale, m = struct.unpack_from("<IfI", vis, 0)
        mant, _ = math.frexp(scale) if math.isfinite(scale) and scale > 0 else (0, 0)
        if not 1 <= r <= 64 or mant != 0.5 or m > n or len(vis) != 12 + 4 * n + 4 * m * r * r:
            fail("chunk VIS1: resolution %d, scale %g, %d maps, length %d" % (r, scale, m, len(vis)))
        f.map_of = np.frombuffer(vis, "<u4", n, 12).copy()
        used = f.map_of[f.map_of != 0xFFFFFFFF]
        if not np.array_equal(used, np.arange(m, dtype=np.uint32)):
            fail("chunk VIS1: the maps are not read once each in probe order")
        halves = np.frombuffer(vis, "<f2", 2 * m * r * r, 12 + 4 * n).astype(np.float64)
        if np.any(~np.isfinite(halves)) or np.any(halves < 0):
            fail("chunk VIS1: a value is negative or not finite")
        mean, dev = (halves * scale).reshape(m, r, r, 2).transpose(3, 0, 1, 2)
        f.visibility_resolution = r
        f.moments = np.stack([mean, dev * dev + mean * mean], axis=-1)
    if b"PNC0" in chunks:
        pnc = body(b"PNC0")
        if len(pnc) < 4:
            fail("chunk PNC0: shorter than its 4-byte count")
        (t,) = struct.unpack_from("<I", pnc, 0)
        if len(pnc) != 4 + 4 * (n + 1) + 24 * t:
            fail("chunk PNC0: length %d for %d lobes" % (len(pnc), t))
        f.lobe_begin = np.frombuffer(pnc, "<u4", n + 1, 4).copy()
        f.lobes = np.frombuffer(pnc, "<f4", 6 * t, 4 + 4 * (n + 1)).reshape(t, 6)
        if f.lobe_begin[0] != 0 or f.lobe_begin[-1] != t or np.any(np.diff(f.lobe_begin.astype(np.int64)) < 0):
            fail("chunk PNC0: the lobe index does not span the lobes")
        if t and data[31] != 0:
            fail("chunk PNC0: punctual lobes with a window")
        lengths = np.sum(f.lobes[:, :3].astype(np.float64) ** 2, axis=1)
        if np.any(np.abs(lengths - 1) >= 1e-4) or np.any(~np.isfinite(f.lobes[:, 3:])) or np.any(f.lobes[:, 3:] < 0):
            fail("chunk PNC0: a lobe's direction is not unit or its illuminance is negative or not finite")
    if b"PNL0" in chunks:
        pnl = body(b"PNL0")
        if f.lobes is None:
            fail("chunk PNL0: without chunk PNC0's lobes")
        if len(pnl) < 4:
            fail("chunk PNL0: shorter than its 4-byte count")
        (k,) = struct.unpack_from("<I", pnl, 0)
        t = len(f.lobes)
        if len(pnl) != 4 + 52 * k + 4 * t:
            fail("chunk PNL0: length %d for %d lights and %d lobes" % (len(pnl), k, t))
        f.sources = []
        for i in range(k):
            v = struct.unpack_from("<I12f", pnl, 4 + 52 * i)
            typ, pos, inten, dirn, ci, co, rng = v[0], np.array(v[1:4]), np.array(v[4:7]), np.array(v[7:10]), v[10], v[11], v[12]
            if typ > 2 or not np.all(np.isfinite(v[1:])) or np.any(inten < 0) or not (-1 <= co < ci <= 1) or rng < 0:
                fail("chunk PNL0: punctual light %d is not valid" % i)
            f.sources.append((typ, pos.astype(np.float64), inten.astype(np.float64), dirn.astype(np.float64), ci, co, rng))
        f.lobe_source = np.frombuffer(pnl, "<u4", t, 4 + 52 * k).copy()
        if np.any((f.lobe_source != 0xFFFFFFFF) & (f.lobe_source >= k)):
            fail("chunk PNL0: a lobe names a light that is not there")
    if b"PSM0" in chunks:
        psm = body(b"PSM0")
        if f.sources is None:
            fail("chunk PSM0: without chunk PNL0's lights")
        (m,) = struct.unpack_from("<I", psm, 0)
        at, f.shadow_maps = 4, {}
        for k in range(m):
            if len(psm) < at + 60:
                fail("chunk PSM0: map %d runs past the chunk" % k)
            src, w, h = struct.unpack_from("<3I", psm, at)
            vec = np.array(struct.unpack_from("<12f", psm, at + 12), np.float64).reshape(4, 3)
            if not (0 < w <= 16384 and 0 < h <= 16384) or len(psm) < at + 60 + 4 * w * h:
                fail("chunk PSM0: map %d has a bad size" % k)
            if src >= len(f.sources) or f.sources[src][0] != 2 or src in f.shadow_maps:
                fail("chunk PSM0: map %d is not of a directional light of the file" % k)
            depth = np.frombuffer(psm, "<f4", w * h, at + 60).reshape(h, w).astype(np.float64)
            if np.any(~np.isfinite(depth)) or np.any(depth < 0) or not np.all(np.isfinite(vec)):
                fail("chunk PSM0: map %d holds a value that is negative or not finite" % k)
            f.shadow_maps[src] = (vec[0], vec[1], vec[2], vec[3], depth)
            at += 60 + 4 * w * h
        if at != len(psm):
            fail("chunk PSM0: length %d, expected %d" % (len(psm), at))
    if b"SHX0" in chunks:
        shx = body(b"SHX0")
        orders_end = (n + 3) // 4 * 4
        f.sh_order = np.frombuffer(shx, "u1", n, 0).copy()
        if not set(np.unique(f.sh_order)) <= {2, 4, 6}:
            fail("chunk SHX0: an SH order is not 2, 4 or 6")
        count = {2: 0, 4: 27, 6: 66}
        floats = sum(count[int(o)] for o in f.sh_order)
        if len(shx) != orders_end + 4 * floats:
            fail("chunk SHX0: length %d, expected %d" % (len(shx), orders_end + 4 * floats))
        values = np.frombuffer(shx, "<f4", floats, orders_end)
        f.sh_high = np.zeros((n, 22, 3), np.float32)
        at = 0
        for p, o in enumerate(f.sh_order):
            k = count[int(o)]
            f.sh_high[p].reshape(-1)[:k] = values[at:at + k]
            at += k
        finite(f.sh_high, "SHX0")
    if b"SHN0" in chunks:
        shn = body(b"SHN0")
        if len(shn) != (n + 3) // 4 * 4 or any(shn[n:]):
            fail("chunk SHN0: length %d for %d probes, or non-zero padding" % (len(shn), n))
        needed = np.frombuffer(shn, "u1", n, 0).copy()
        stored = f.sh_order if f.sh_order is not None else np.full(n, 2, np.uint8)
        ok = np.where(needed < 2, stored == 2, needed == stored)
        if not set(np.unique(needed)) <= {0, 1, 2, 4, 6} or not np.all(ok):
            fail("chunk SHN0: a needed SH order does not match the stored one")
        f.sh_order = needed
        if f.sh_high is None:
            f.sh_high = np.zeros((n, 22, 3), np.float32)
    if b"META" in chunks:
        meta = body(b"META")
        if b"\0" in meta:
            fail("chunk META: contains a NUL byte")
        f.metadata = meta.decode("utf-8")
    return f


# ---- SH (SPEC §4, SHR0 and SHX0) -----------------------------------------------------------

def sh_basis_l2(n):
    x, y, z = n
    return np.array([0.282094791773878143, 0.488602511902919921 * y, 0.488602511902919921 * z,
                     0.488602511902919921 * x, 1.092548430592079070 * x * y,
                     1.092548430592079070 * y * z, 0.315391565252520006 * (3 * z * z - 1),
                     1.092548430592079070 * x * z, 0.546274215296039535 * (x * x - y * y)])


def sh_basis_band(l, n):
    """Y_lm for m = -l..l (index m + l), from SPEC §4's recurrences."""
    x, y, z = n
    out = np.zeros(2 * l + 1)
    re, im, p_mm = 1.0, 0.0, 1.0
    for m in range(l + 1):
        if m > 0:
            re, im = re * x - im * y, re * y + im * x
            p_mm *= 2 * m - 1
        p = p_mm
        if l > m:
            prev, cur = p_mm, z * (2 * m + 1) * p_mm
            for k in range(m + 2, l + 1):
                prev, cur = cur, ((2 * k - 1) * z * cur - (k + m - 1) * prev) / (k - m)
            p = cur
        k_lm = math.sqrt((2 * l + 1) / (4 * math.pi) * math.factorial(l - m) / math.factorial(l + m))
        if m == 0:
            out[l] = k_lm * p
        else:
            out[l + m] = math.sqrt(2) * k_lm * p * re
            out[l - m] = math.sqrt(2) * k_lm * p * im
    return out


def irradiance_from_sh(sh, high, n):
    """E(n) in lux from (9, 3) radiance SH, plus (22, 3) bands 4 and 6 when given."""
    e = (A_L2 * sh_basis_l2(n)) @ sh.astype(np.float64)
    if high is not None:
        w = np.concatenate([A4 * sh_basis_band(4, n), A6 * sh_basis_band(6, n)])
        e = e + w @ high.astype(np.float64)
    return e


def lobe_residual(lobe, order, n):
    """What bands 0..min(order, 2), plus 4 and 6 up to `order`, miss of one lobe (direction,
    illuminance: a row of PNC0) at normal n (SPEC PNC0)."""
    lobe = np.asarray(lobe, np.float64)
    t = float(lobe[:3] @ np.asarray(n, np.float64))
    p = [1.0, t]
    for b in range(1, 6):
        p.append(((2 * b + 1) * t * p[b] - b * p[b - 1]) / (b + 1))
    band = sum(A_L2_BANDS[b] * (2 * b + 1) / (4 * math.pi) * p[b] for b in range(min(order, 2) + 1))
    if order >= 4:
        band += A4 * 9 / (4 * math.pi) * p[4]
    if order >= 6:
        band += A6 * 13 / (4 * math.pi) * p[6]
    return (max(0.0, t) - band) * lobe[3:]


def punctual_residual(f, probe, n):
    """What probe's stored bands miss of its exact punctual lights at normal n (chunk PNC0)."""
    out = np.zeros(3)
    if f.lobes is None:
        return out
    order = 2 if f.sh_order is None else max(2, int(f.sh_order[probe]))
    for lobe in f.lobes[f.lobe_begin[probe]:f.lobe_begin[probe + 1]]:
        out += lobe_residual(lobe, order, n)
    return out


def shadow_map_visibility(smap, p):
    """A PSM0 map's visibility at p: percentage-closer, bilinear over four texels (SPEC §6.6)."""
    origin, u, v, d, depth = smap
    h, w = depth.shape
    r = np.asarray(p, np.float64) - origin
    s, t, z = float(r @ u) / float(u @ u), float(r @ v) / float(v @ v), float(r @ d)
    if s < 0 or s > 1 or t < 0 or t > 1:
        return 1.0
    bias = 2 * math.sqrt(float(u @ u) / (w * w) + float(v @ v) / (h * h))
    x, y = min(max(s * w - 0.5, 0.0), w - 1.0), min(max(t * h - 0.5, 0.0), h - 1.0)
    x0, y0 = int(x), int(y)
    x1, y1 = min(x0 + 1, w - 1), min(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    lit = lambda i, j: 1.0 if z <= depth[j, i] + bias else 0.0
    return (1 - fy) * ((1 - fx) * lit(x0, y0) + fx * lit(x1, y0)) + fy * ((1 - fx) * lit(x0, y1) + fx * lit(x1, y1))


def source_illuminance(src, p):
    """E_perp (RGB) of a PNL0 light at p and the unit direction to it (SPEC §6.6)."""
    typ, pos, inten, dirn, ci, co, rng = src
    if typ == 2:
        return inten.copy(), -dirn
    d = pos - np.asarray(p, np.float64)
    r2 = float(d @ d)
    if not r2 > 0:
        return np.zeros(3), np.array([0.0, 1.0, 0.0])
    r = math.sqrt(r2)
    l = d / r
    fall = 1.0 / r2
    if rng > 0:
        fall *= min(max(1.0 - (r / rng) ** 4, 0.0), 1.0)
    if typ == 1:
        a = min(max((-(dirn @ l) - co) / max(0.001, ci - co), 0.0), 1.0)
        fall *= a * a
    return inten * fall, l


def probe_irradiance(f, probe, n):
    e = irradiance_from_sh(f.sh[probe], None if f.sh_high is None else f.sh_high[probe], n)
    return e + punctual_residual(f, probe, n)


# ---- run-time interpolation (SPEC §6) -------------------------------------------------------

def octahedral_encode(d):
    x, y, z = (np.float32(v) for v in d)
    l1 = abs(x) + abs(y) + abs(z)
    u, v = x / l1, z / l1
    if y < 0:
        u, v = ((1 - abs(v)) * (1 if u >= 0 else -1), (1 - abs(u)) * (1 if v >= 0 else -1))
    return np.float32(0.5) * np.float32(u) + np.float32(0.5), np.float32(0.5) * np.float32(v) + np.float32(0.5)


class Interpolator:
    def __init__(self, f, visibility=True):
        self.f = f
        self.pos = f.positions.astype(np.float64)
        self.visibility = visibility and f.visibility_resolution > 0

    def barycentric(self, p):
        """(M, 4) barycentric coordinates of p in every cell (SPEC §6.2)."""
        f, c = self.f, self.f.cells
        m = len(c)
        b = np.zeros((m, 4))
        if f.dimension == 0:
            b[:, 0] = 1
            return b
        a = self.pos[c[:, 0]]
        d = p - a
        if f.dimension == 1:
            e = self.pos[c[:, 1]] - a
            t = np.einsum("ij,ij->i", d, e) / np.einsum("ij,ij->i", e, e)
            b[:, 0], b[:, 1] = 1 - t, t
        elif f.dimension == 2:
            e1, e2 = self.pos[c[:, 1]] - a, self.pos[c[:, 2]] - a
            nrm = np.cross(e1, e2)
            nn = np.einsum("ij,ij->i", nrm, nrm)
            b1 = np.einsum("ij,ij->i", np.cross(d, e2), nrm) / nn
            b2 = np.einsum("ij,ij->i", np.cross(e1, d), nrm) / nn
            b[:, 0], b[:, 1], b[:, 2] = 1 - b1 - b2, b1, b2
        else:
            e1, e2, e3 = (self.pos[c[:, j]] - a for j in (1, 2, 3))
            vol = np.einsum("ij,ij->i", e1, np.cross(e2, e3))
            b1 = np.einsum("ij,ij->i", d, np.cross(e2, e3)) / vol
            b2 = np.einsum("ij,ij->i", e1, np.cross(d, e3)) / vol
            b3 = np.einsum("ij,ij->i", e1, np.cross(e2, d)) / vol
            b[:, 0], b[:, 1], b[:, 2], b[:, 3] = 1 - b1 - b2 - b3, b1, b2, b3
        return b

    def outer_weights(self, p):
        """Barycentrics of p in every outer cell's swept triangle, and which are valid."""
        h = self.f.hull
        q = self.pos[h["vertices"]]                            # (H, 3, 3)
        nv = h["normals"].astype(np.float64)[h["vertices"]]     # (H, 3, 3)

        def f_of(t):
            s = q + t[:, None, None] * nv
            a = s[:, 0]
            return np.einsum("ij,ij->i", np.cross(s[:, 1] - a, s[:, 2] - a), p - a)

        count = len(q)
        e = p - q[:, 0]
        scale = np.linalg.norm(e, axis=1) + np.linalg.norm(q[:, 1] - q[:, 0], axis=1)
        lo = np.zeros(count)
        valid = f_of(lo) > 0
        hi = np.full(count, -1.0)
        for k in range(1, 61):
            t = scale * 1e-3 * 1.35 ** k
            open_ = valid & (hi < 0)
            fv = f_of(t)
            hi = np.where(open_ & (fv <= 0), t, hi)
            lo = np.where(open_ & (fv > 0), t, lo)
        valid &= hi >= 0
        hi = np.where(valid, hi, 1.0)
        for _ in range(44):
            mid = 0.5 * (lo + hi)
            pos = f_of(mid) > 0
            lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
        t = 0.5 * (lo + hi)
        s = q + t[:, None, None] * nv
        a = s[:, 0]
        e1, e2, d = s[:, 1] - a, s[:, 2] - a, p - a
        nn = np.cross(e1, e2)
        n2 = np.einsum("ij,ij->i", nn, nn)
        valid &= n2 > 0
        n2 = np.where(n2 > 0, n2, 1.0)
        b1 = np.einsum("ij,ij->i", np.cross(d, e2), nn) / n2
        b2 = np.einsum("ij,ij->i", np.cross(e1, d), nn) / n2
        return np.stack([1 - b1 - b2, b1, b2], axis=1), valid

    def weights(self, point):
        """(probes, weights, inside) for a point: SPEC §6.1-6.4."""
        f = self.f
        p = np.asarray(point, np.float64)
        count = f.dimension + 1
        b = self.barycentric(p)
        lo = b[:, :count].min(axis=1)
        best = int(np.argmax(lo))
        if lo[best] >= -INSIDE_TOLERANCE:
            probes, w, inside = f.cells[best, :count], b[best, :count], True
        else:
            probes = None
            if f.hull is not None and len(f.hull["vertices"]):
                ob, valid = self.outer_weights(p)
                olo = np.where(valid, ob.min(axis=1), -np.inf)
                o = int(np.argmax(olo))
                if valid[o]:
                    probes, w, inside = f.hull["vertices"][o], ob[o], False
            if probes is None:
                probes, w, inside = f.cells[best, :count], b[best, :count], False
        w = np.maximum(w, 0.0)
        w = (w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / len(w))).astype(np.float32)
        if self.visibility:
            v = np.array([float(w[j]) * float(self.visibility_of(int(probes[j]), p))
                          for j in range(len(w))])
            if v.sum() > 1e-12:
                w = (v / v.sum()).astype(np.float32)
        return np.asarray(probes, np.int64), w, inside

    def visibility_of(self, probe, p):
        """Chebyshev visibility of point p from a probe (SPEC §6.5)."""
        r = self.f.visibility_resolution
        index = probe if self.f.map_of is None else int(self.f.map_of[probe])
        if index == 0xFFFFFFFF:
            return np.float32(1)
        pf = np.asarray(p, np.float32).astype(np.float64)
        d = pf - self.f.positions[probe].astype(np.float64)
        dist = math.sqrt(float(d @ d))
        if not dist > 0:
            return np.float32(1)
        s, t = octahedral_encode(d / dist)
        fx = min(max(float(s) * r - 0.5, 0.0), r - 1.0)
        fy = min(max(float(t) * r - 0.5, 0.0), r - 1.0)
        x0, y0 = int(fx), int(fy)
        x1, y1 = min(x0 + 1, r - 1), min(y0 + 1, r - 1)
        ax, ay = fx - x0, fy - y0
        mm = self.f.moments[index].astype(np.float64)
        v = (1 - ay) * ((1 - ax) * mm[y0, x0] + ax * mm[y0, x1]) + ay * ((1 - ax) * mm[y1, x0] + ax * mm[y1, x1])
        mean, mean2 = v
        if dist <= mean:
            return np.float32(1)
        var = max(mean2 - mean * mean, 1e-4 * mean * mean + 1e-12)
        cheb = var / (var + (dist - mean) ** 2)
        return np.float32(cheb ** 3)

    def sh_at(self, point):
        probes, w, _ = self.weights(point)
        sh = np.tensordot(w.astype(np.float64), self.f.sh[probes].astype(np.float64), 1)
        high = None
        if self.f.sh_high is not None:
            high = np.tensordot(w.astype(np.float64), self.f.sh_high[probes].astype(np.float64), 1)
        return sh, high

    def irradiance(self, point, normal):
        sh, high = self.sh_at(point)
        e = irradiance_from_sh(sh, high, normal)
        if self.f.lobes is not None:
            probes, w, _ = self.weights(point)
            for j, wj in zip(probes, w):
                e = e + float(wj) * punctual_residual(self.f, int(j), normal)
            if getattr(self.f, "lobe_source", None) is not None:
                n = np.asarray(normal, np.float64)
                seen = np.zeros(len(self.f.sources))
                for j, wj in zip(probes, w):
                    for k in range(self.f.lobe_begin[j], self.f.lobe_begin[j + 1]):
                        s_k = int(self.f.lobe_source[k])
                        if s_k == 0xFFFFFFFF:
                            continue
                        lobe = self.f.lobes[k].astype(np.float64)
                        e = e - float(wj) * max(0.0, float(n @ lobe[:3])) * lobe[3:]
                        seen[s_k] += float(wj)
                for s_k, src in enumerate(self.f.sources):
                    el, l = source_illuminance(src, point)
                    if not np.any(el > 0):
                        continue
                    reached = sum(float(wj) for j, wj in zip(probes, w)
                                  if np.any(source_illuminance(src, self.f.positions[j])[0] > 0))
                    maps = getattr(self.f, "shadow_maps", None) or {}
                    if s_k in maps:
                        share = shadow_map_visibility(maps[s_k], point)
                    else:
                        share = min(1.0, seen[s_k] / reached) if reached > 0 else 1.0
                    e = e + share * max(0.0, float(n @ l)) * el
        return e


if __name__ == "__main__":
    pf = read_probe_file(sys.argv[1])
    print("%s: v%d.%d, %d probes, %d cells (dimension %d)%s%s" % (
        sys.argv[1], pf.version[0], pf.version[1], len(pf.positions), len(pf.cells), pf.dimension,
        ", visibility %d^2" % pf.visibility_resolution if pf.visibility_resolution else "",
        ", bands 4/6" if pf.sh_high is not None else ""))
