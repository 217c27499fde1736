#!/usr/bin/env python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""The option reference, from the one place options are declared: runs `probebake --help` and
each verb's --help and writes the man page (docs/probebake.1) and the Markdown reference
(docs/cli.md) from what they list. With --check, writes nothing and fails when either file
differs from what it would write (tests/CMakeLists.txt runs it so).
  scripts/make_cli_reference.py PROBEBAKE [--check]"""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VERBS = ["", "info", "sample", "compare", "evaluate", "export", "plan", "bake-shard", "merge"]

DESCRIPTION = (
    "probebake places light probes in a glTF 2.0 scene (a grid over its bounds, authored markers "
    "and volumes, or given positions), bakes spherical-harmonic radiance at each with Embree path "
    "tracing (L2, with bands 4 and 6 where a probe needs them), tetrahedralizes the probes for "
    "run-time interpolation and writes a versioned, checksummed probe file (formats/SPEC.md), "
    "optionally with EXR debug images and a JSON report. Same inputs and settings give the same "
    "bytes for any thread count.")
EXIT_STATUS = (
    "0 success; 64 usage; 65 bad input (malformed scene, positions or probe file); 69 unsupported "
    "feature (a required glTF extension, glTF 1.0); 70 internal error; 71 out of memory (also an "
    "estimate beyond the memory available, before any work); 74 I/O error; 130 interrupted. "
    "compare: 0 pass, 1 warning, 2 failure, 3 not comparable, 4 unreadable. On a non-zero exit "
    "nothing is written and earlier outputs are left intact.")
EXAMPLES = [
    "probebake scene.glb -o probes.bin --quality final --debug-dir debug",
    "probebake scene.glb -o probes.bin --dry-run",
    "probebake evaluate probes.bin scene.glb --json report.json",
    "probebake compare golden.bin probes.bin --fail 0.02 --json",
    "probebake export probes.bin --to godot -o probes.tres",
    "probebake plan scene.glb -o plan.pbp && probebake bake-shard plan.pbp --shard 0/4 -o s.0",
]


def help_of(binary, verb):
    args = [binary] + ([verb] if verb else []) + ["--help"]
    return subprocess.run(args, capture_output=True, text=True, check=True).stdout


def parse(text):
    """(about, usage, [(section, flags, type, help)])"""
    lines = text.split("\n")
    about, usage, entries, section = [], "", [], None
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("Usage: "):
            usage = line[len("Usage: "):]
        elif line in ("Positionals:", "Options:"):
            section = line[:-1]
        elif section and re.match(r"^  \S", line):
            m = re.match(r"^  (\S+)(?: (.*?))?(?:\s{2,}(.*))?$", line)
            flags, rest, text_ = m.group(1), (m.group(2) or "").strip(), m.group(3) or ""
            if not text_ and i + 1 < len(lines) and re.match(r"^ {20,}\S", lines[i + 1]):
                i += 1
                text_ = lines[i].strip()
            entries.append((section, flags, rest, text_))
        elif section is None and not usage and line.strip():
            about.append(line.rstrip())
        i += 1
    return about, usage, entries


def roff(s):
    s = s.replace("\\", "\\\\").replace("-", "\\-")
    return "\\&" + s if s.startswith((".", "'")) else s


def man_page(version, pages):
    out = ['.\\" SPDX-License-Identifier: AGPL-3.0-or-later',
           '.\\" Written by scripts/make_cli_reference.py from probebake --help: edit the options there.',
           '.TH PROBEBAKE 1 "" "%s" "User Commands"' % version,
           ".SH NAME", "probebake \\- offline light-probe baker for glTF 2.0 scenes", ".SH SYNOPSIS"]
    for verb, (_, usage, _) in pages:
        out += [".B " + roff(usage), ".br"]
    out += [".SH DESCRIPTION", roff(DESCRIPTION)]
    for verb, (about, usage, entries) in pages:
        out.append(".SH " + (verb.upper() if verb else "BAKE") + " OPTIONS")
        if verb:
            out.append(roff(" ".join(a for a in about if not a.startswith("  "))))
        if verb == "plan" and same_options(pages, "plan"):
            out.append("Every bake option (above): the plan's, with the outputs merge's.")
            continue
        for section, flags, kind, text in entries:
            if flags == "-h,--help":
                continue
            out += [".TP", ".B " + roff(flags) + ((" " + roff(kind)) if kind else ""), roff(text)]
    out += [".SH EXIT STATUS", roff(EXIT_STATUS), ".SH EXAMPLES", ".nf"]
    out += [roff(e) for e in EXAMPLES]
    out += [".fi", ".SH SEE ALSO", ".BR oiiotool (1),", ".BR idiff (1);",
            "formats/SPEC.md (the probe file), docs/cli.md, docs/engine_exports.md, docs/schemas/."]
    return "\n".join(out) + "\n"


def same_options(pages, verb):
    d = dict(pages)
    names = lambda v: [e[1] for e in d[v][2] if e[0] == "Options"]
    return names(verb) == names("")


def markdown(version, pages):
    out = ["# probebake command-line reference", "",
           "Written by `scripts/make_cli_reference.py` from `probebake --help` (%s); the man page"
           " `docs/probebake.1` is written from the same. Exit codes: README." % version, ""]
    for verb, (about, usage, entries) in pages:
        out += ["## " + ("probebake (bake)" if not verb else "probebake " + verb), ""]
        prose = [a for a in about if not a.startswith("  ")]
        forms = [a.strip() for a in about if a.startswith("  ")]
        out += [" ".join(prose), "", "    " + usage, ""]
        if forms:
            out += ["Every verb:", ""] + ["    " + f for f in forms] + [""]
        if verb == "plan" and same_options(pages, "plan"):
            out += ["Every bake option: the plan's, with the outputs merge's.", ""]
            continue
        out += ["| option | type, default | meaning |", "|---|---|---|"]
        for section, flags, kind, text in entries:
            if flags == "-h,--help":
                continue
            cell = lambda s: s.replace("|", "\\|")
            out.append("| `%s` | %s | %s |" % (flags, cell(kind), cell(text)))
        out.append("")
    return "\n".join(out)


def main():
    binary = sys.argv[1]
    check = "--check" in sys.argv[2:]
    version = subprocess.run([binary, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    pages = [(v, parse(help_of(binary, v))) for v in VERBS]
    files = {os.path.join(ROOT, "docs", "probebake.1"): man_page(version, pages),
             os.path.join(ROOT, "docs", "cli.md"): markdown(version, pages)}
    stale = []
    for path, text in files.items():
        old = open(path).read() if os.path.exists(path) else None
        if old == text:
            continue
        if check:
            stale.append(path)
        else:
            open(path, "w").write(text)
    if stale:
        print("make_cli_reference: out of date (run scripts/make_cli_reference.py build/apps/probebake): "
              + ", ".join(stale), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
