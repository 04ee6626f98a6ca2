#!/usr/bin/env bash
# tests/cli/bench_specimen.sh — `arenite bench --specimen DIR` times a saved clumped
# specimen between its own platens and ends with the documented line (grain- and
# sphere-steps/s, grains, spheres, steps, threads); one and two threads load it alike;
# a bad combination of options is refused with exit 2. Also: every arenite process runs
# with the OpenMP wait policy it chose (passive) unless the user set one, and says which
# in summary.json. Usage: bench_specimen.sh ARENITE SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

ucs=$src/examples/ucs.toml
small=(--set sample.grains=150 --set sample.diameter_mm=12 --set sample.height_mm=24
  --set sample.seed=3 --set sample.target_porosity=0.28 --set sample.target_coordination_number=7)
"$bin" sample "$ucs" "${small[@]}" --no-skeleton-check --out "$work/specimen" >"$work/log" 2>&1 ||
  fail "arenite sample failed: $(tail -3 "$work/log")"

for t in 1 2; do
  "$bin" bench --specimen "$work/specimen" --steps 100 --threads $t >"$work/bench$t" 2>&1 ||
    fail "bench --specimen --threads $t failed: $(tail -3 "$work/bench$t")"
  last=$(tail -1 "$work/bench$t")
  [[ $last =~ ^particle_steps_per_s=[0-9.e+]+\ spheres_per_s=[0-9.e+]+\ grains=150\ spheres=([0-9]+)\ steps=100\ threads=$t$ ]] ||
    fail "unexpected last line: $last"
  [ "${BASH_REMATCH[1]}" -gt 150 ] || fail "a clumped specimen has more spheres than grains: $last"
done
f1=$(grep "top platen force" "$work/bench1")
f2=$(grep "top platen force" "$work/bench2")
[ -n "$f1" ] && [ "$f1" = "$f2" ] || fail "one and two threads load the specimen differently: '$f1' / '$f2'"

"$bin" bench --specimen "$work/specimen" --grains 500 >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "--specimen with --grains: exit $rc, expected 2"
"$bin" bench --specimen "$work/none" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "--specimen of a missing directory: exit $rc, expected 2"
"$bin" bench --specimen "$work/specimen" --clumped >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "--specimen with --clumped: exit $rc, expected 2"

run=(--threads 1 --set test.max_steps=50 --set output.vtk=false --set output.plots=false
  --set output.progress=off --set "test.specimen_dir=\"$work/specimen\"")
policy() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["performance"]["omp_wait_policy"])' "$1/summary.json"; }
env -u OMP_WAIT_POLICY "$bin" run "$ucs" "${run[@]}" --out "$work/chosen" >/dev/null 2>&1 ||
  fail "the run without OMP_WAIT_POLICY failed"
[ "$(policy "$work/chosen")" = passive ] || fail "wait policy chosen: $(policy "$work/chosen"), expected passive"
OMP_WAIT_POLICY=active "$bin" run "$ucs" "${run[@]}" --out "$work/user" >/dev/null 2>&1 ||
  fail "the run with OMP_WAIT_POLICY=active failed"
[ "$(policy "$work/user")" = active ] || fail "the user's wait policy was not kept: $(policy "$work/user")"
cmp -s "$work/chosen/curve.csv" "$work/user/curve.csv" || fail "the wait policy changed the results"
echo "bench_specimen: OK"
