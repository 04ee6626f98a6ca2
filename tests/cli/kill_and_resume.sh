#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/kill_and_resume.sh — a run killed with SIGKILL mid-way and resumed from its last
# checkpoint ends bitwise identical to the run that was never stopped (summary except its
# performance block, curve.csv, cracks.csv, VTK files, plots and the final engine state);
# likewise after SIGINT (exit 130, checkpoint written) and SIGTERM (143), and when the newest
# checkpoint is corrupt (resume falls back to the previous one and says so). UCS and
# triaxial (a checkpoint during consolidation). Usage: kill_and_resume.sh ARENITE SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1

fail() { echo "FAIL: $*" >&2; exit 1; }

# count_checkpoints DIR: number of complete checkpoint files
count_checkpoints() { ls "$1/checkpoints" 2>/dev/null | grep -c '^ckpt-[0-9]*\.arck$' || true; }

# wait_for_checkpoints DIR N PID: until DIR has N checkpoints (the run must still be going)
wait_for_checkpoints() {
  for _ in $(seq 1 6000); do
    [ "$(count_checkpoints "$1")" -ge "$2" ] && return 0
    kill -0 "$3" 2>/dev/null || fail "the run ended before $2 checkpoints were written"
    sleep 0.02
  done
  fail "no $2 checkpoints in $1 after 120 s"
}

# same_run A B: everything but summary.performance is identical
same_run() {
  /usr/bin/python3 - "$1" "$2" <<'PY' || fail "summaries of $1 and $2 differ"
import json, sys
a, b = (json.load(open(d + "/summary.json")) for d in sys.argv[1:3])
pa, pb = a.pop("performance"), b.pop("performance")
bad = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
if bad:
    print("differing summary sections:", bad)
    sys.exit(1)
assert pb["resumed_from_step"] is not None, "the resumed summary does not say it was resumed"
PY
  for f in curve.csv cracks.csv vtk/grains.pvd vtk/bonds.pvd plots/stress_strain.png; do
    cmp -s "$1/$f" "$2/$f" || fail "$f differs between $1 and $2"
  done
  for f in "$1"/vtk/*.vtu; do cmp -s "$f" "$2/vtk/$(basename "$f")" || fail "$(basename "$f") differs"; done
  local last
  last=$(ls "$1/checkpoints" | sort -t- -k2 -n | tail -1)
  cmp -s "$1/checkpoints/$last" "$2/checkpoints/$last" || fail "final state $last differs"
}

for kind in ucs triaxial; do
  cfg=$src/examples/$kind.toml
  set_args=(--set sample.packing=lattice --set sample.grains=200 --set output.checkpoint_every_steps=8000 --set output.checkpoints_kept=50)
  [ $kind = triaxial ] && set_args+=(--set test.confining_pressure_mpa=10)

  "$bin" run "$cfg" "${set_args[@]}" --out "$work/$kind-straight" >/dev/null 2>&1
  n=$(count_checkpoints "$work/$kind-straight")
  [ "$n" -ge 4 ] || fail "$kind: only $n checkpoints in a run with checkpoint_every_steps = 8000"

  # SIGKILL after the second checkpoint
  "$bin" run "$cfg" "${set_args[@]}" --out "$work/$kind-killed" >/dev/null 2>&1 &
  pid=$!
  wait_for_checkpoints "$work/$kind-killed" 2 $pid
  kill -9 $pid
  wait $pid 2>/dev/null || true
  [ ! -e "$work/$kind-killed/summary.json" ] || fail "$kind: a killed run left a summary.json"
  "$bin" resume "$work/$kind-killed" >/dev/null 2>"$work/resume.err" || { cat "$work/resume.err"; fail "$kind: resume failed"; }
  grep -q "continuing" "$work/resume.err" || fail "$kind: resume did not say where it continues from"
  same_run "$work/$kind-straight" "$work/$kind-killed"
  echo "ok: $kind SIGKILL + resume is bitwise identical"
done

# SIGINT and SIGTERM: a checkpoint is written, exit 128 + signal, resume completes identically
for sig in INT TERM; do
  d=$work/ucs-$sig
  "$bin" run "$src/examples/ucs.toml" --set sample.packing=lattice --set sample.grains=200 --set output.checkpoint_every_steps=8000 \
    --set output.checkpoints_kept=50 --out "$d" >/dev/null 2>"$work/sig.err" &
  pid=$!
  wait_for_checkpoints "$d" 1 $pid
  kill -$sig $pid
  set +e
  wait $pid
  rc=$?
  set -e
  want=130
  [ $sig = TERM ] && want=143
  [ $rc -eq $want ] || { cat "$work/sig.err"; fail "SIG$sig: exit code $rc, expected $want"; }
  grep -q "arenite resume" "$work/sig.err" || fail "SIG$sig: the message does not say how to resume"
  "$bin" resume "$d" >/dev/null 2>&1 || fail "SIG$sig: resume failed"
  same_run "$work/ucs-straight" "$d"
  echo "ok: SIG$sig writes a checkpoint, exits $want, resume is bitwise identical"
done

# a corrupt newest checkpoint: resume names it, falls back to the previous one
d=$work/ucs-corrupt
"$bin" run "$src/examples/ucs.toml" --set sample.packing=lattice --set sample.grains=200 --set output.checkpoint_every_steps=8000 \
  --set output.checkpoints_kept=50 --out "$d" >/dev/null 2>&1 &
pid=$!
wait_for_checkpoints "$d" 3 $pid
kill -9 $pid
wait $pid 2>/dev/null || true
newest=$(ls "$d/checkpoints" | grep '^ckpt-[0-9]*\.arck$' | sort -t- -k2 -n | tail -1)
truncate -s 1000 "$d/checkpoints/$newest"
"$bin" resume "$d" >/dev/null 2>"$work/corrupt.err" || { cat "$work/corrupt.err"; fail "resume after a corrupt checkpoint failed"; }
grep -q "skipped newer invalid checkpoints" "$work/corrupt.err" || fail "the corrupt checkpoint was not reported"
grep -q "$newest" "$work/corrupt.err" || fail "the corrupt checkpoint's name was not given"
same_run "$work/ucs-straight" "$d"
echo "ok: a truncated newest checkpoint is reported and skipped"

# a numerical fault: exit 3, the diagnostic names the grains, the cause and the last good
# checkpoint, which exists and verifies; no summary is written
d=$work/unstable
set +e
"$bin" run "$src/examples/ucs.toml" --set sample.packing=lattice --set sample.grains=200 --set engine.max_overlap_fraction=0.001 \
  --set output.checkpoint_every_steps=2000 --out "$d" >/dev/null 2>"$work/unstable.err"
rc=$?
set -e
[ $rc -eq 3 ] || { cat "$work/unstable.err"; fail "instability: exit $rc, expected 3"; }
grep -q "excessive overlap" "$work/unstable.err" || fail "instability: no cause in the message"
grep -q "grain id" "$work/unstable.err" || fail "instability: the grains are not named"
good=$(sed -n 's/.*last good checkpoint: \([^;]*\);.*/\1/p' "$work/unstable.err")
[ -n "$good" ] && [ -f "$good" ] || fail "instability: last good checkpoint '$good' not named or missing"
[ ! -e "$d/summary.json" ] || fail "instability: a summary was written"
"$bin" resume "$d" >/dev/null 2>"$work/unstable-resume.err" && fail "resuming the unstable run should meet the instability again"
grep -q "excessive overlap" "$work/unstable-resume.err" || fail "the resumed unstable run did not meet the same fault"
echo "ok: an instability exits 3 and names the last good checkpoint ($(basename "$good"))"

# nothing to resume: exit 2 with a clear message
mkdir -p "$work/empty"
set +e
"$bin" resume "$work/empty" 2>"$work/empty.err"
rc=$?
set -e
[ $rc -eq 2 ] || fail "resume of a directory without checkpoints: exit $rc, expected 2"
grep -q "no checkpoint in" "$work/empty.err" || fail "unclear message: $(cat "$work/empty.err")"
echo "ok: resume without checkpoints exits 2"
