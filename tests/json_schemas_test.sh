#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Every JSON document the command line writes validates against its schema in docs/schemas
# (report, info, compare, evaluate, export, unity, --progress json events), and carries its
# "schema" key. Skips (77) without python3-jsonschema.
# Usage: json_schemas_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
PY=${PROBEBAKE_PYTHON:-/usr/bin/python3}
"$PY" -c "import jsonschema" 2>/dev/null || { echo "no jsonschema for $PY: skipped"; exit 77; }
S="$SRC/docs/schemas"
"$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/a.bin" --quality draft --report "$T/report.json" \
  --evaluate 8 --progress json --radiance-cache bounce 2>"$T/events" || fail "bake"
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/b.bin" --quality draft --seed 2 || fail "second bake"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/c.bin" --samples 8 || fail "third bake"
"$PB" info --json --probes "$T/a.bin" >"$T/info.json" || fail "info"
"$PB" compare "$T/a.bin" "$T/a.bin" --json >"$T/compare_pass.json" || fail "compare pass"
"$PB" compare "$T/a.bin" "$T/b.bin" --json >"$T/compare_fail.json"; [ $? -eq 2 ] || fail "compare fail"
"$PB" compare "$T/a.bin" "$T/c.bin" --json >"$T/compare_nc.json"; [ $? -eq 3 ] || fail "compare not comparable"
"$PB" evaluate -q "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --count 8 --samples 256 --json "$T/evaluate.json" || fail "evaluate"
"$PB" export "$T/a.bin" --to json -o "$T/export.json" || fail "export json"
"$PB" export "$T/a.bin" --to unity -o "$T/unity.json" || fail "export unity"
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/d.bin" --quality draft --dry-run >"$T/dryrun.json" || fail "dry run"
# A failing run under --progress json: its error is the last event, on every verb.
for verb in "" plan bake-shard merge evaluate; do
  case $verb in
    "") args=("$T/none.gltf" -o "$T/x.bin") ;; plan) args=(plan "$T/none.gltf" -o "$T/x.pbp") ;;
    bake-shard) args=(bake-shard "$T/none.pbp" --shard 0/1 -o "$T/x.bin") ;;
    merge) args=(merge "$T/none.pbp" "$T/none.shard" -o "$T/x.bin") ;;
    evaluate) args=(evaluate "$T/none.bin" "$SRC/scenes/cornell_box.gltf") ;;
  esac
  "$PB" "${args[@]}" --progress json 2>>"$T/events" && fail "${verb:-bake} of a missing file succeeded"
  tail -n 1 "$T/events" | grep -q '^{"event":"error","message":".*none' || fail "${verb:-bake}: no error event"
done
"$PY" - "$S" "$T" <<'PY' || fail "schema validation"
import json, sys
import jsonschema
schemas, t = sys.argv[1], sys.argv[2]
def check(doc_path, name):
    schema = json.load(open("%s/%s.schema.json" % (schemas, name)))
    jsonschema.Draft202012Validator.check_schema(schema)
    doc = json.load(open(doc_path)) if isinstance(doc_path, str) else doc_path
    jsonschema.validate(doc, schema, cls=jsonschema.Draft202012Validator)
    return doc
for doc, name in [("report", "report"), ("info", "info"), ("compare_pass", "compare"),
                  ("compare_fail", "compare"), ("compare_nc", "compare"), ("evaluate", "evaluate"),
                  ("export", "export"), ("unity", "unity"), ("dryrun", "dryrun")]:
    d = check("%s/%s.json" % (t, doc), name)
    assert d["schema"] == "probebake.%s/1" % name, (doc, d["schema"])
events = [json.loads(line) for line in open(t + "/events")]
for e in events:
    check(e, "progress")
assert sum(e["event"] == "error" for e in events) == 5, events
# A document that breaks its schema is caught (the schemas are not vacuous).
bad = json.load(open(t + "/info.json"))
bad["probes"][0]["radiance_sh"] = bad["probes"][0]["radiance_sh"][:8]
try:
    check(bad, "info")
    sys.exit("a broken info document validated")
except jsonschema.ValidationError:
    pass
print("schemas: 9 documents and %d progress events valid" % len(events))
PY
finish "json schemas"
