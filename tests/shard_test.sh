#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Sharded bakes (docs/scale.md "Sharded bakes"): plan + N shards + merge give the one-machine bake's
# bytes for any N and thread count; merge refuses, with one line naming the file, a missing,
# duplicated, foreign, differently set, differently split or corrupt shard; a killed shard is
# re-run alone, and a killed checkpointed bake resumes from its finished slices.
# Usage: shard_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
cd "$T" || exit 1

# The one-machine bake, then the sharded one, for each case: options, shard counts.
sharded_matches() {
  local name=$1 scene=$2 counts=$3; shift 3
  "$PB" -q "$SRC/scenes/$scene" -o "$name.one.bin" "$@" || { fail "$name: one-machine bake"; return; }
  "$PB" plan -q "$SRC/scenes/$scene" -o "$name.pbp" "$@" || { fail "$name: plan"; return; }
  for n in $counts; do
    rm -f "$name".shard.*
    for ((i = 0; i < n; ++i)); do
      "$PB" bake-shard -q "$name.pbp" --shard "$i/$n" -o "$name.shard.$i" --threads $((1 + i % 2)) ||
        fail "$name: shard $i/$n"
    done
    "$PB" merge "$name.pbp" "$name".shard.* -o "$name.merged.$n.bin" 2>"$name.merge.$n.err" ||
      { fail "$name: merge of $n: $(cat "$name.merge.$n.err")"; continue; }
    cmp -s "$name.one.bin" "$name.merged.$n.bin" || fail "$name: $n shards differ from the one-machine bake"
    # The merge streams its shards exactly when no whole-set stage runs.
    if grep -q "streamed (one shard in memory at a time)" "$name.merge.$n.err"; then
      [ "${STREAMS:-0}" = 1 ] || fail "$name: the merge streamed, though a whole-set stage runs"
    else
      [ "${STREAMS:-0}" = 0 ] || fail "$name: the merge did not stream its shards"
    fi
  done
}
# The default bake (target rounds, SH orders, depth maps, the radiance cache when auto picks it).
sharded_matches cornell_default cornell_box.gltf "1 3 7"
# Probe priority (prune and refine run in the merge), a point light, the cache forced on.
sharded_matches rooms_priority two_rooms.gltf "2 5" --quality draft --prune-error 0.05 --refine-error 0.1 --evaluate 32
STREAMS=1 sharded_matches point_cache point_light_room.gltf "4" --quality draft --radiance-cache bounce --sh-order 2
# Fixed samples and no target: the merge holds one shard at a time (sun lobes, shadow maps,
# deringing; SH orders up to 6, --evaluate, float32 maps).
STREAMS=1 sharded_matches stream_sun sunlit_object.gltf "1 4" --samples 16 --dering --sh-half
STREAMS=1 sharded_matches stream_rooms two_rooms.gltf "3" --samples 16 --sh-order auto --evaluate 16
STREAMS=1 sharded_matches stream_full cornell_box.gltf "2" --samples 8 --visibility-encoding full

# Refusals: exit 65, one line on stderr naming the file, no output, an earlier output intact.
P=cornell_default
"$PB" plan -q "$SRC/scenes/cornell_box.gltf" -o other_seed.pbp --seed 9
"$PB" bake-shard -q other_seed.pbp --shard 1/3 -o other_seed.1 || fail "shard of the other seed's plan"
"$PB" plan -q "$SRC/scenes/two_rooms.gltf" -o other_scene.pbp
"$PB" bake-shard -q other_scene.pbp --shard 1/3 -o other_scene.1 || fail "shard of the other scene's plan"
rm -f $P.shard.*
for i in 0 1 2; do "$PB" bake-shard -q $P.pbp --shard $i/3 -o $P.shard.$i; done
"$PB" bake-shard -q $P.pbp --shard 1/2 -o split2.1
head -c 4000 $P.shard.1 > truncated.1
cp $P.shard.1 flipped.1 && printf '\x55' | dd of=flipped.1 bs=1 seek=3000 conv=notrunc status=none
echo "earlier" > merged.bin
refuses() {
  local what=$1 names=$2; shift 2
  "$PB" merge "$P.pbp" "$@" -o merged.bin 2>err.txt
  local code=$?
  [ $code -eq 65 ] || fail "$what: exit $code, not 65"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$what: $(wc -l < err.txt) lines on stderr"
  grep -q -- "$names" err.txt || fail "$what: the error does not name $names: $(cat err.txt)"
  [ "$(cat merged.bin)" = "earlier" ] || fail "$what: the earlier output changed"
  echo "  $what: $(cat err.txt)"
}
refuses "missing shard" "shard 1 of 3 is missing" $P.shard.0 $P.shard.2
refuses "duplicated shard" "$P.shard.2: shard 2 of 3 again" $P.shard.0 $P.shard.1 $P.shard.2 $P.shard.2
refuses "another plan" "other_scene.1: from another plan" $P.shard.0 other_scene.1 $P.shard.2
refuses "other settings" "other_seed.1: baked with other settings" $P.shard.0 other_seed.1 $P.shard.2
refuses "another split" "split2.1: a shard of 2" $P.shard.0 split2.1 $P.shard.2
refuses "truncated shard" "truncated.1: the shard file is 4000 bytes, but its header says" $P.shard.0 truncated.1 $P.shard.2
refuses "flipped byte" "flipped.1: the shard file is truncated or corrupt" $P.shard.0 flipped.1 $P.shard.2
refuses "not a shard" "$P.pbp: not a probebake shard file" $P.shard.0 $P.pbp $P.shard.2
# The same refusals from a merge that streams its shards (stream_full's 2).
P=stream_full
head -c 4000 $P.shard.1 > truncated_s.1
cp $P.shard.1 flipped_s.1 && printf '\x55' | dd of=flipped_s.1 bs=1 seek=3000 conv=notrunc status=none
refuses "streamed: missing shard" "shard 1 of 2 is missing" $P.shard.0
refuses "streamed: duplicated shard" "$P.shard.0: shard 0 of 2 again" $P.shard.0 $P.shard.0 $P.shard.1
refuses "streamed: other settings" "other_scene.1: baked with other settings" $P.shard.0 other_scene.1
refuses "streamed: truncated shard" "truncated_s.1: the shard file is 4000 bytes, but its header says" $P.shard.0 truncated_s.1
refuses "streamed: flipped byte" "flipped_s.1: the shard file is truncated or corrupt" $P.shard.0 flipped_s.1
P=cornell_default
ls -a | grep -q '\.merged.bin.tmp' && fail "a refused merge left a temporary"

# A plan whose scene changed is refused by the shard; plan options that cannot be sharded.
cp "$SRC/scenes/cornell_box.gltf" moved.gltf
"$PB" plan -q moved.gltf -o moved.pbp --quality draft || fail "plan of a copy"
sed -i 's/"name"/"name" /' moved.gltf
"$PB" bake-shard moved.pbp --shard 0/2 -o moved.0 2>err.txt
[ $? -eq 65 ] && grep -q "moved.gltf: changed since moved.pbp was made" err.txt || fail "changed scene: $(cat err.txt)"
# The same for a file the scene's import reads beside it: an external buffer changed after the
# plan is refused by the shard and by the merge, naming the buffer.
python3 - "$SRC/scenes/cornell_box.gltf" <<'PY'
import base64, json, sys
g = json.load(open(sys.argv[1]))
uri = g["buffers"][0]["uri"]
open("external.bin", "wb").write(base64.b64decode(uri.split(",", 1)[1]))
g["buffers"][0]["uri"] = "external.bin"
json.dump(g, open("external.gltf", "w"))
PY
"$PB" plan -q external.gltf -o external.pbp --quality draft || fail "plan of a scene with an external buffer"
"$PB" bake-shard -q external.pbp --shard 0/1 -o external.0 || fail "shard of an unchanged external buffer"
printf '\0' >> external.bin
"$PB" bake-shard external.pbp --shard 0/1 -o external.1 2>err.txt
[ $? -eq 65 ] && [ ! -e external.1 ] && grep -q "external.bin: changed since external.pbp was made" err.txt ||
  fail "changed external buffer, shard: $(cat err.txt)"
"$PB" merge external.pbp external.0 -o external.merged.bin 2>err.txt
[ $? -eq 65 ] && [ ! -e external.merged.bin ] && grep -q "external.bin: changed since" err.txt ||
  fail "changed external buffer, merge: $(cat err.txt)"
"$PB" plan "$SRC/scenes/cornell_box.gltf" -o fb.pbp --feedback-passes 1 2>err.txt
[ $? -eq 64 ] && [ ! -e fb.pbp ] || fail "plan with feedback passes: $(cat err.txt)"
"$PB" plan "$SRC/scenes/cornell_box.gltf" -o dd.pbp --debug-dir dbg 2>err.txt
[ $? -eq 64 ] && [ ! -e dd.pbp ] || fail "plan with --debug-dir: $(cat err.txt)"
"$PB" "$SRC/scenes/cornell_box.gltf" -o fb.bin --checkpoint fbck --feedback-passes 1 2>err.txt
[ $? -eq 64 ] && [ ! -e fb.bin ] || fail "checkpoint with feedback passes: $(cat err.txt)"
"$PB" bake-shard $P.pbp --shard 3/3 -o bad 2>err.txt
[ $? -eq 64 ] || fail "--shard 3/3 accepted"
# A shard goes to a file: -o - is refused and makes no file named '-'.
"$PB" bake-shard $P.pbp --shard 0/3 -o - 2>err.txt
[ $? -eq 64 ] && [ ! -e ./- ] || fail "bake-shard -o - accepted"
# Only digits, a slash, digits: a sign or a space is refused.
for s in " 0/2" "+0/2" "-0/2" "0/+2" "0/2 " "0//2" "/2" "0/"; do
  "$PB" bake-shard $P.pbp --shard "$s" -o bad 2>err.txt
  [ $? -eq 64 ] && [ ! -e bad ] || fail "--shard '$s' accepted"
done

# Memory: a plan checks only its own peak, so a bake too large for one machine (a 2.5 GB
# address-space limit, 744k probes with 16x16 maps: a shard of all of them ~3.1 GB) is
# planned; its one shard is refused (exit 71, one line naming the plan), an eighth is baked.
(ulimit -v 2500000; exec "$PB" plan -q "$SRC/scenes/cornell_box.gltf" -o big.pbp --samples 1 \
  --spacing 0.006 --adaptive-levels 0 --max-probes 1000000) 2>err.txt || fail "plan of a large bake: $(cat err.txt)"
(ulimit -v 2500000; exec "$PB" bake-shard -q big.pbp --shard 0/1 -o big.0) 2>err.txt
[ $? -eq 71 ] && [ ! -e big.0 ] && [ "$(wc -l < err.txt)" -eq 1 ] &&
  grep -q "big.pbp: out of memory: shard 0 of 1 (.* probes) needs an estimated" err.txt ||
  fail "a shard too large: $(cat err.txt)"
(ulimit -v 2500000; exec "$PB" bake-shard -q big.pbp --shard 0/8 -o big.0) 2>err.txt ||
  fail "an eighth of the large bake: $(cat err.txt)"

# A killed shard is re-run alone: no shard file after the kill, the same bytes after the re-run.
"$PB" bake-shard -q $P.pbp --shard 0/3 -o killed.0 &
pid=$!
sleep 0.3
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
[ -e killed.0 ] && ! cmp -s killed.0 $P.shard.0 && fail "a killed shard left a partial file"
"$PB" bake-shard -q $P.pbp --shard 0/3 -o killed.0 && cmp -s killed.0 $P.shard.0 ||
  fail "the re-run shard differs"

# A checkpointed bake equals the plain one; killed after its first slice, it resumes from the
# slices it wrote and still gives the same bytes.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o ck.bin --checkpoint ck || fail "checkpointed bake"
cmp -s ck.bin $P.one.bin || fail "the checkpointed bake differs from the plain one"
resumed=0
for attempt in 1 2 3; do
  rm -rf ck2
  "$PB" -q "$SRC/scenes/cornell_box.gltf" -o ck2.bin --checkpoint ck2 &
  pid=$!
  while kill -0 $pid 2>/dev/null; do
    [ -e ck2/shard.0.bin ] && { kill -9 $pid; break; }
    sleep 0.01
  done
  wait $pid 2>/dev/null
  [ -e ck2.bin ] && continue  # finished before the kill: try again
  "$PB" "$SRC/scenes/cornell_box.gltf" -o ck2.bin --checkpoint ck2 2>err.txt || fail "resume"
  grep -q "checkpoint: ck2/plan.pbp taken up" err.txt || fail "the resume did not take up the plan"
  taken=$(sed -n 's/.*checkpoint: \([0-9]*\) of \([0-9]*\) slices taken up.*/\1/p' err.txt)
  [ "${taken:-0}" -ge 1 ] || fail "the resume took up no slice: $(grep checkpoint err.txt)"
  cmp -s ck2.bin $P.one.bin || fail "the resumed bake differs"
  echo "  killed after the first slice, resumed: $(grep 'slices taken up' err.txt | sed 's/^probebake: //')"
  resumed=1
  break
done
[ $resumed -eq 1 ] || fail "never caught the checkpointed bake between slices"
# Other options in the same folder: the old checkpoint is not taken up.
"$PB" "$SRC/scenes/cornell_box.gltf" -o ck3.bin --checkpoint ck --quality draft 2>err.txt || fail "draft in ck"
grep -q "taken up (placement" err.txt && fail "a checkpoint of other options was taken up"

# No verb writes over what it reads: the plan, the shards, the config, the scene and its
# external buffer (64, one line, the input intact). bake-shard -o scene.gltf or the config, and
# merge -o a shard, wrote over them with exit 0.
mkdir -p guard && cd guard || exit 1
external_buffer_scene
echo 'samples = 4' >c.toml
"$PB" plan -q scene.gltf -o g.pbp --config c.toml || fail "guard: plan"
"$PB" bake-shard -q g.pbp --shard 0/1 -o g.0 || fail "guard: shard"
md5sum scene.gltf scene.bin c.toml g.pbp g.0 >sums
guarded() {
  "$@" 2>err.txt
  local code=$?
  [ $code -eq 64 ] || fail "guard: $* -> exit $code, not 64"
  grep -q "an output would overwrite the input" err.txt || fail "guard: $*: $(cat err.txt)"
  md5sum -c --quiet sums || fail "guard: $* changed an input"
}
guarded "$PB" bake-shard g.pbp --shard 0/1 -o ./scene.gltf
guarded "$PB" bake-shard g.pbp --shard 0/1 -o c.toml
guarded "$PB" bake-shard g.pbp --shard 0/1 -o scene.bin
guarded "$PB" merge g.pbp g.0 -o g.0
guarded "$PB" merge g.pbp g.0 -o ./g.pbp
guarded "$PB" merge g.pbp g.0 -o m.bin --report c.toml
guarded "$PB" scene.gltf -o c.toml --config c.toml
guarded "$PB" scene.gltf -o scene.bin --samples 4
guarded "$PB" plan scene.gltf -o scene.bin --samples 4
cd .. || exit 1

# A shard changed while a streamed merge runs is refused, not merged in: replaced by another
# valid one (its checksum made right) between the first and second passes, or its depth maps
# edited in place between the second and third. The merge is stopped (SIGSTOP) at the stage
# line that ends a pass, the shard changed, and the merge continued.
"$PB" plan -q "$SRC/scenes/cornell_box.gltf" -o race.pbp --samples 1 --spacing 0.015 --quality draft
for i in 0 1 2 3 4 5; do "$PB" bake-shard -q race.pbp --shard $i/6 -o race.$i; done
craft() {  # a copy of shard $1 in $2, one depth-map byte changed; its checksum right again with "crc"
  /usr/bin/python3 - "$1" "$2" "$3" "$SRC/formats/python" <<'PY'
import sys
sys.path.insert(0, sys.argv[4])
from probebake_reader import crc32c
b = bytearray(open(sys.argv[1], "rb").read())
b[len(b) - 4 - 1000] ^= 0x01
if sys.argv[3] == "crc":
    b[-4:] = crc32c(bytes(b[:-4])).to_bytes(4, "little")
open(sys.argv[2], "wb").write(bytes(b))
PY
}
for pass in 2 3; do
  cp race.5 kept.5
  if [ $pass = 2 ]; then craft race.5 crafted.5 crc; line="streamed (one shard"; else craft race.5 crafted.5 edit; line="depth maps kept"; fi
  echo "earlier" >race.bin
  "$PB" merge race.pbp race.? -o race.bin 2>race.err &
  pid=$!
  until grep -q "$line" race.err 2>/dev/null; do kill -0 $pid 2>/dev/null || break; done
  kill -STOP $pid
  if [ $pass = 2 ]; then
    mv crafted.5 race.5
  else
    at=$(($(stat -c %s race.5) - 1004))
    dd if=crafted.5 of=race.5 bs=1 skip=$at seek=$at count=1 conv=notrunc status=none
  fi
  kill -CONT $pid
  wait $pid
  rc=$?
  [ $rc -eq 65 ] || fail "a shard changed before pass $pass: exit $rc, not 65: $(tail -1 race.err)"
  grep -q "^error: race.5: changed while it was merged" race.err || fail "pass $pass: $(tail -1 race.err)"
  [ "$(cat race.bin)" = earlier ] || fail "pass $pass: the earlier output changed"
  mv kept.5 race.5
done
finish shard_test
