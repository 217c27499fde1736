#!/usr/bin/env python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""For scripts/same_bytes.sh --settings-may-change: whether two output folders differ only in
what a change to the provenance may change. Probe files: every chunk but META byte-identical
(the header's version_minor and the offsets may move); META's lines listed as changed keys.
EXRs: the same pixels (idiff); their metadata may carry the settings. JSON reports: the same
but for the META text they repeat. Other files: the same bytes. Prints the changed META keys; exit 1 on any other difference.
  scripts/same_but_settings.py DIR_A DIR_B"""
import json
import os
import re
import struct
import subprocess
import sys


def chunks(path):
    data = open(path, "rb").read()
    header_size, count = struct.unpack_from("<II", data, 12)
    out = {}
    for k in range(count):
        tag, _, offset, length, _, _ = struct.unpack_from("<4sIQQII", data, header_size + 32 * k)
        out[tag.decode()] = data[offset:offset + length]
    return out


def meta(blob):
    return dict(line.split("=", 1) for line in blob.decode().splitlines() if "=" in line)


def load(path):
    """JSON whose timing and memory lines same_bytes.sh deleted (a trailing comma may be left)."""
    return json.loads(re.sub(r",(\s*[}\]])", r"\1", open(path).read()))


def strip(j):
    """A report without the META text it repeats (key "metadata") and the META chunk's size."""
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k != "metadata" and not (k == "meta" and isinstance(v, int))}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j


def main():
    a_dir, b_dir = sys.argv[1], sys.argv[2]
    bad, keys = [], set()
    for root, _, files in os.walk(a_dir):
        for f in files:
            a = os.path.join(root, f)
            b = os.path.join(b_dir, os.path.relpath(a, a_dir))
            if not os.path.exists(b):
                bad.append(b + " missing")
                continue
            if open(a, "rb").read() == open(b, "rb").read():
                continue
            if f.endswith(".bin"):
                ca, cb = chunks(a), chunks(b)
                if set(ca) != set(cb) or any(ca[t] != cb[t] for t in ca if t != "META"):
                    bad.append(a + ": chunks besides META differ")
                ma, mb = meta(ca.get("META", b"")), meta(cb.get("META", b""))
                keys |= {k for k in set(ma) | set(mb) if ma.get(k) != mb.get(k) and k != "settings_hash"}
            elif f.endswith(".json"):
                if strip(load(a)) != strip(load(b)):
                    bad.append(a + ": differs beyond its metadata")
            elif f.endswith(".exr"):
                if subprocess.run(["idiff", "-q", "-fail", "0", "-warn", "0", a, b]).returncode != 0:
                    bad.append(a + ": pixels differ")
            else:
                bad.append(a + " differs")
    print("  META keys changed: " + (", ".join(sorted(keys)) or "none"))
    for line in bad:
        print("  " + line)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
