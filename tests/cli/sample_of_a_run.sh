#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/sample_of_a_run.sh — `arenite sample RUN.toml` builds the specimen that
# `arenite run RUN.toml` would use (one [sample] schema, issue 16): a run of the saved
# specimen gives the same curve.csv bitwise as the run that built its own; a run config
# that loads a saved specimen is refused (exit 2, nothing written), and a wrong [test] key
# is refused as `arenite run` refuses it. Usage: sample_of_a_run.sh ARENITE SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fail() { echo "FAIL: $*" >&2; exit 1; }

ucs=$src/examples/ucs.toml
small=(--set sample.grains=150 --set sample.diameter_mm=12 --set sample.height_mm=24
  --set sample.seed=3 --set sample.target_porosity=0.28 --set sample.target_coordination_number=7)
"$bin" sample "$ucs" "${small[@]}" --no-skeleton-check --out "$work/specimen" >"$work/log" 2>&1 ||
  fail "arenite sample on the run config failed: $(tail -3 "$work/log")"
grep -q "the specimen of the run" "$work/log" || fail "the log does not say it builds the run's specimen"
run=(--threads 1 --set test.max_steps=2000 --set output.vtk=false --set output.plots=false
  --set output.progress=off)
"$bin" run "$ucs" "${small[@]}" "${run[@]}" --out "$work/built" >/dev/null 2>&1 || fail "the run failed"
"$bin" run "$ucs" "${small[@]}" "${run[@]}" --set "test.specimen_dir=\"$work/specimen\"" \
  --out "$work/saved" >/dev/null 2>&1 || fail "the run of the saved specimen failed"
cmp -s "$work/built/curve.csv" "$work/saved/curve.csv" ||
  fail "the saved specimen is not the one the run builds (curve.csv differs)"

"$bin" sample "$ucs" "${small[@]}" --set "test.specimen_dir=\"$work/specimen\"" \
  --out "$work/refused" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "a run config with specimen_dir: exit $rc, expected 2"
grep -q "nothing to build" "$work/err" || fail "no reason given: $(cat "$work/err")"
[ ! -e "$work/refused" ] || fail "the refused build left $work/refused behind"

"$bin" sample "$ucs" "${small[@]}" --set test.stop_stress_fractoin=0.5 \
  --out "$work/typo" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "a wrong [test] key: exit $rc, expected 2"
grep -q "stop_stress_fractoin" "$work/err" || fail "the wrong key is not named: $(cat "$work/err")"
echo "sample_of_a_run: ok"
