# SPDX-License-Identifier: AGPL-3.0-or-later
"""Helpers shared by the chart and reference scripts: CSV rows out, matplotlib in, the
reference folder and probebake binary options."""
import csv
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def write_csv(path, rows):
    """Writes a list of dicts (all with the same keys, in order) as CSV with a header."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def pyplot():
    """matplotlib.pyplot on the Agg backend, or None when matplotlib is missing
    (Debian: python3-matplotlib)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def add_probebake_arg(ap):
    """--probebake: the binary the script runs (default: this tree's build)."""
    ap.add_argument("--probebake", default=os.path.join(ROOT, "build", "apps", "probebake"))


def add_reference_args(ap):
    """--reference (the team's shared/reference folder, or $PROBEBAKE_REFERENCE_DIR) and
    --probebake."""
    ap.add_argument("--reference", default=os.environ.get(
        "PROBEBAKE_REFERENCE_DIR", os.path.join(ROOT, "..", "shared", "reference")))
    add_probebake_arg(ap)


def reference_missing(args):
    """True, after saying so, when the reference folder is absent (the caller exits 77)."""
    if os.path.isdir(args.reference):
        return False
    print("no reference folder at %s: skipped" % args.reference)
    return True


def save_chart(fig, axes, out, legend_size=8, dpi=None):
    """Grids and legends on `axes`, then OUT.png; reports OUT.csv and OUT.png as written."""
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(out + ".png", **({"dpi": dpi} if dpi else {}))
    print("wrote %s.csv and %s.png" % (out, out))


def machine():
    """This machine as a docs table states it: CPU model, threads, system."""
    import platform
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return "%s, %d threads, %s" % (cpu, os.cpu_count() or 0, platform.system())


def write_page(path, lines):
    """A docs page of these lines, written and printed."""
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
