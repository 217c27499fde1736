#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# SIGINT and SIGTERM stop every verb the same way (README "Exit codes"): exit 130, one error
# line, no output and no temporary left, an earlier output intact — in the middle of the work
# and in the middle of writing the file.
# Usage: signal_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
cd "$T" || exit 1
SCENE="$SRC/scenes/cornell_box.gltf"

# stopped SIGNAL WAIT_FOR OUTPUT -- command...: starts the command, waits until WAIT_FOR (a
# stderr line pattern, or "tmp" for the output's temporary) appears, sends SIGNAL, and checks
# the stop. Returns 1 when the command had finished before the signal went (not caught).
stopped() {
  local sig=$1 wait_for=$2 out=$3
  shift 4
  echo "earlier" >"$out"
  "$@" 2>err.txt &
  local pid=$! sent=0 deadline=$((SECONDS + 120))
  while kill -0 $pid 2>/dev/null && [ $SECONDS -lt $deadline ]; do
    if [ "$wait_for" = tmp ]; then
      compgen -G ".$out.tmp-*" >/dev/null && { kill -"$sig" $pid && sent=1; break; }
    else
      grep -q -- "$wait_for" err.txt && { kill -"$sig" $pid && sent=1; break; }
      sleep 0.01
    fi
  done
  wait $pid
  local rc=$?
  if [ $sent = 0 ] || [ $rc -eq 0 ]; then
    [ "$wait_for" = tmp ] && [ $rc -eq 0 ] && return 1  # the write ended first
    fail "$* ($sig at '$wait_for'): exit $rc, the signal $([ $sent = 1 ] && echo ignored || echo never sent)"
    return 0
  fi
  [ $rc -eq 130 ] || fail "$* ($sig at '$wait_for'): exit $rc, not 130: $(cat err.txt)"
  [ "$(grep -c '^error: ' err.txt)" -eq 1 ] || fail "$* ($sig): not one error line: $(cat err.txt)"
  grep -q '^error: .*interrupted' err.txt || fail "$* ($sig): the error does not say interrupted: $(cat err.txt)"
  [ "$(cat "$out")" = earlier ] || fail "$* ($sig): the earlier $out changed"
  compgen -G ".*.tmp-*" >/dev/null && fail "$* ($sig): a temporary was left: $(ls -a | grep tmp-)"
  echo "  $sig at '$wait_for': $* -> 130, $(grep '^error: ' err.txt)"
  return 0
}

# In the middle of the work: a long bake of each verb.
"$PB" plan -q "$SCENE" -o long.pbp --samples 200000 --quality draft || fail "plan"
"$PB" -q "$SCENE" -o small.bin --quality draft || fail "small bake"
stopped INT "bake:" out.bin -- "$PB" "$SCENE" -o out.bin --samples 200000 --threads 1
stopped TERM "bake:" out.bin -- "$PB" "$SCENE" -o out.bin --samples 200000 --threads 1
stopped TERM "bake:" shard.bin -- "$PB" bake-shard long.pbp --shard 0/2 -o shard.bin --threads 1
stopped INT "evaluate:" e.json -- "$PB" evaluate small.bin "$SCENE" --samples 200000 --json e.json --threads 1
# plan: the signal while TetGen runs in its child; the plan is not written.
stopped TERM "place:" big.pbp -- "$PB" plan "$SCENE" -o big.pbp --samples 1 --spacing 0.008 \
  --max-probes 400000 --visibility-resolution 0

# In the middle of writing: a ~15 MB file (110k probes), caught while its temporary exists.
BIG=(--samples 1 --spacing 0.0115 --visibility-resolution 0 --quality draft)
"$PB" plan -q "$SCENE" -o big.pbp "${BIG[@]}" || fail "big plan"
"$PB" bake-shard -q big.pbp --shard 0/1 -o big.shard || fail "big shard"
for verb in bake merge; do
  caught=0
  for attempt in 1 2 3 4 5; do
    if [ $verb = bake ]; then
      stopped TERM tmp out.bin -- "$PB" "$SCENE" -o out.bin "${BIG[@]}" && caught=1
    else
      stopped INT tmp out.bin -- "$PB" merge big.pbp big.shard -o out.bin && caught=1
    fi
    [ $caught = 1 ] && break
  done
  [ $caught = 1 ] || fail "$verb: never caught the write in progress"
done
finish "signals"
