#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/stop_checks.sh — a run acts on SIGTERM within a second however long its record
# interval is, and stops at max_steps exactly (issue 22, defect 6: at 1e-4 /s SIGTERM took
# 44 s, `max_steps = 1` ran 56 steps):
#   - at 1e-4 /s (one curve record every ~1e6 steps) SIGTERM ends the run in < 5 s with exit
#     143 and a checkpoint in the middle of a record interval; its resume ends bitwise as the
#     run that was never stopped (curve.csv, cracks.csv, final checkpoint);
#   - max_steps = 1 runs one loading step; a lattice that holds fewer grains than asked
#     says so (defect 12: 150 asked became 78 without a word).
# Small lattice runs (150 grains requested, one thread). Usage: stop_checks.sh ARENITE SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fail() { echo "FAIL: $*" >&2; exit 1; }

ucs=$src/examples/ucs.toml
args=(--threads 1 --set sample.packing=lattice --set sample.grains=150 --set output.plots=false
  --set output.vtk=false --set test.axial_strain_rate_per_s=1e-4 --set test.max_steps=100000)

"$bin" run "$ucs" "${args[@]}" --out "$work/straight" >/dev/null 2>&1 || fail "the straight run failed"
rows=$(($(wc -l <"$work/straight/curve.csv") - 1))
[ "$rows" -le 3 ] || fail "expected at most 3 curve rows at 1e-4 /s, got $rows (the test needs long record intervals)"

"$bin" run "$ucs" "${args[@]}" --out "$work/stopped" >/dev/null 2>"$work/err" &
pid=$!
for _ in $(seq 1 500); do [ -e "$work/stopped/curve.csv" ] && break; sleep 0.01; done
sleep 0.5
kill -0 $pid 2>/dev/null || fail "the run ended before it could be stopped"
t0=$(date +%s%N)
kill -TERM $pid
wait $pid
rc=$?
ms=$((($(date +%s%N) - t0) / 1000000))
[ $rc -eq 143 ] || fail "SIGTERM: exit $rc, expected 143"
[ $ms -lt 5000 ] || fail "SIGTERM took $ms ms to act (the check ran only between curve records?)"
grep -q "Continue with: arenite resume" "$work/err" || fail "no resume hint after SIGTERM: $(cat "$work/err")"
echo "ok: SIGTERM acted in $ms ms at 1e-4 /s"

"$bin" resume "$work/stopped" >/dev/null 2>&1 || fail "resume of the stopped run failed"
for f in curve.csv cracks.csv; do
  cmp -s "$work/straight/$f" "$work/stopped/$f" || fail "$f of the stopped and resumed run differs from the straight run's"
done
last=$(ls "$work/straight/checkpoints" | sort -t- -k2 -n | tail -1)
cmp -s "$work/straight/checkpoints/$last" "$work/stopped/checkpoints/$last" || fail "final state $last differs"
echo "ok: resumed from mid-record, bitwise the straight run"

"$bin" run "$ucs" --threads 1 --set sample.packing=lattice --set sample.grains=150 --set output.plots=false \
  --set output.vtk=false --set test.max_steps=1 --out "$work/one" >/dev/null 2>"$work/err" || fail "the max_steps = 1 run failed"
grep -q "note: sample.grains = 150 asked; the lattice cylinder holds" "$work/err" ||
  fail "no note that the lattice holds fewer grains than asked: $(cat "$work/err")"
n=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['numerics']['loading_steps'])" "$work/one/summary.json")
[ "$n" = 1 ] || fail "max_steps = 1 ran $n loading steps"
echo "ok: max_steps = 1 ran 1 loading step"
echo "stop_checks: all cases passed"
