#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/vnotch_kill_and_resume.sh — a V-notch run killed with SIGKILL mid-way and resumed
# with `arenite resume DIR` ends bitwise identical to the run that was never stopped
# (curve.csv, cracks.csv, summary.json but its performance block, the PSA load steps, the
# final engine state): the V-notch test is an instance of the lab-test protocol, its state
# (face stages, curve rows, speed ramp) goes into the checkpoints like any test's.
# A small lattice block (300 grains, 8 000 loading steps), a few seconds in Release. Usage: vnotch_kill_and_resume.sh ARENITE SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1

fail() { echo "FAIL: $*" >&2; exit 1; }
count_checkpoints() { ls "$1/checkpoints" 2>/dev/null | grep -c '^ckpt-[0-9]*\.arck$' || true; }

cfg=$src/examples/vnotch.toml
set_args=(--set sample.grains=300 --set test.max_steps=8000 --set output.checkpoint_every_steps=1800 --set output.checkpoints_kept=50
  --set output.plots=false --set output.vtk=false --set output.progress=off)

"$bin" run "$cfg" "${set_args[@]}" --out "$work/straight" >/dev/null 2>&1
n=$(count_checkpoints "$work/straight")
[ "$n" -ge 4 ] || fail "only $n checkpoints in a V-notch run with checkpoint_every_steps = 3000"

# SIGKILL once the second checkpoint is there
"$bin" run "$cfg" "${set_args[@]}" --out "$work/killed" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 6000); do
  [ "$(count_checkpoints "$work/killed")" -ge 2 ] && break
  kill -0 $pid 2>/dev/null || fail "the run ended before 2 checkpoints were written"
  sleep 0.01
done
kill -9 $pid
wait $pid 2>/dev/null || true
[ ! -e "$work/killed/summary.json" ] || fail "the killed run got as far as its summary: kill earlier"
"$bin" resume "$work/killed" >/dev/null 2>"$work/resume.err" || { cat "$work/resume.err"; fail "resume failed"; }
grep -q "continuing" "$work/resume.err" || fail "resume did not say where it continues from"

/usr/bin/python3 - "$work/straight" "$work/killed" <<'PY' || fail "the summaries differ"
import json, sys
a, b = (json.load(open(d + "/summary.json")) for d in sys.argv[1:3])
pa, pb = a.pop("performance"), b.pop("performance")
bad = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
if bad:
    print("differing summary sections:", bad)
    sys.exit(1)
assert pb["resumed_from_step"] is not None, "the resumed summary does not say it was resumed"
assert a["test"]["type"] == "vnotch"
PY
for f in curve.csv cracks.csv psa/psa_load_steps.csv psa/grids/field_P050.csv; do
  cmp -s "$work/straight/$f" "$work/killed/$f" || fail "$f differs"
done
last=$(ls "$work/straight/checkpoints" | sort -t- -k2 -n | tail -1)
cmp -s "$work/straight/checkpoints/$last" "$work/killed/checkpoints/$last" || fail "final state $last differs"
echo "ok: V-notch SIGKILL + resume is bitwise identical ($n checkpoints)"
