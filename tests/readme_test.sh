#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The README is a manual: at most 300 lines; every verb in its Usage block; every option it
# names is one the binary declares; every measured number in it (a percentage, seconds, a ray
# rate, a ratio) sits in a block a script rewrites, and that script exists; and the tree
# never speaks of how it was made (the word for a work period, built below, appears nowhere).
#   tests/readme_test.sh PROBEBAKE SOURCE_DIR
set -uo pipefail
PB=$1 SRC=$2
fail() { echo "FAIL: $*"; exit 1; }
README="$SRC/README.md"
[ "$(wc -l <"$README")" -le 300 ] || fail "README.md has $(wc -l <"$README") lines, more than 300"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$PB" --help >"$T/help.txt"
for verb in info sample compare evaluate export plan bake-shard merge; do
  "$PB" "$verb" --help >>"$T/help.txt" || fail "$verb --help"
  grep -qE "^    probebake $verb " "$README" || fail "README's Usage lacks probebake $verb"
done
python3 - "$README" "$T/help.txt" "$SRC" <<'PY' || exit 1
import os, re, sys
readme, help_text, src = open(sys.argv[1]).read(), open(sys.argv[2]).read(), sys.argv[3]
declared = set(re.findall(r"--[a-z0-9][a-z0-9-]*", help_text))
named = set(re.findall(r"(?<![\w/-])--[a-z0-9][a-z0-9-]*", readme))
unknown = sorted(named - declared)
assert not unknown, "README names options the binary does not declare: %s" % unknown
# Measured numbers only inside a block a script writes ("<!-- NAME: written by scripts/X -->").
blocks = list(re.finditer(r"<!-- ([\w-]+): written by (scripts/[\w.]+) -->(.*?)<!-- \1: end -->", readme, re.S))
for b in blocks:
    assert os.path.exists(os.path.join(src, b.group(2))), b.group(2) + " is missing"
outside = readme
for b in reversed(blocks):
    outside = outside[:b.start()] + outside[b.end():]
measured = re.findall(r"\d[\d.,]*\s?(?:%|s\b|ms\b|Mrays/s|×(?!\s?\d))", re.sub(r"```.*?```", "", outside, flags=re.S))
assert not measured, "measured numbers outside a script's block: %s" % measured[:10]
PY
if git -C "$SRC" rev-parse >/dev/null 2>&1; then
  word="sess"; word+="ion"
  hits=$(git -C "$SRC" grep -nIiw "$word" -- . ':!LICENSE' | head -5)
  [ -z "$hits" ] || fail "\"$word\" in the tree: $hits"
fi
echo "readme: ok"
