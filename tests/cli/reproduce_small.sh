#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/reproduce_small.sh — `arenite reproduce` end to end on a tiny builder specimen
# (150 grains in a 12 x 24 mm cylinder, porosity 0.28: the smallest the builder packs in
# seconds), one seed: the calibration of the calibrated set (calibration.json, material.toml,
# at most 8 simulations) and both sets' twelve runs (the ten compression runs and two
# Brazilian discs), every one with its summary under DIR/<set>/runs/<run>/; report.md with
# the two sets, the findings table, the side-by-side tables, the Mohr–Coulomb lines and the
# figures; progress lines; --set outside sample.* and --seeds 2 with --specimen refused
# with exit 2 before anything is built.
# Usage: reproduce_small.sh ARENITE SOURCE_DIR
set -uo pipefail
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fail() { echo "FAIL: $*"; exit 1; }

"$bin" reproduce --out "$work/bad" --set material.stiffness_ratio=3 >"$work/bad.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--set material.* gave exit $rc (want 2): $(cat "$work/bad.log")"
grep -q "only sample.\* keys" "$work/bad.log" || fail "no reason given: $(cat "$work/bad.log")"
[ ! -e "$work/bad/specimen" ] || fail "a specimen was built for a refused command"
mkdir -p "$work/nospec"
"$bin" reproduce --out "$work/bad2" --specimen "$work/nospec" --seeds 2 >"$work/bad2.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--specimen with --seeds 2 gave exit $rc (want 2): $(cat "$work/bad2.log")"
[ ! -e "$work/bad2" ] || fail "an output directory was made for a refused command"

out=$work/study
"$bin" reproduce --grains 150 --seeds 1 --set sample.diameter_mm=12 --set sample.height_mm=24 \
  --set sample.target_porosity=0.28 --set sample.target_coordination_number=7 --out "$out" \
  >"$work/log" 2>&1
rc=$?
[ $rc -eq 0 ] || { tail -30 "$work/log"; fail "reproduce exited $rc"; }
grep -q "24/24 done" "$work/log" || fail "no '24/24 done' progress line"
for set in as_stated calibrated; do
  n=$(ls "$out"/$set/runs/{ucs,triaxial,brazilian}_*/summary.json | wc -l)
  [ "$n" -eq 12 ] || fail "$n summaries in $set, want 12"
done
cal=$out/calibrated/calibration.json
[ -s "$cal" ] && [ -s "$out/calibrated/material.toml" ] || fail "no calibration.json or material.toml"
python3 - "$cal" <<'PY' || fail "calibration.json: not converged within 8 simulations"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["status"] == "converged" and 1 <= j["simulations"] <= 8, (j["status"], j["simulations"])
assert sorted(p["name"] for p in j["parameters"]) == ["modulus_scale", "strength_scale"]
PY
grep -q "file = .*calibrated/material.toml" "$out/calibrated/runs/triaxial_15MPa_K1.toml" ||
  fail "the calibrated runs do not read the calibrated material"
grep -q "stiffness_ratio = 1" "$out/calibrated/runs/triaxial_15MPa_K1.toml" || fail "K = 1 not set"
report=$out/report.md
for want in "## The two sets" "**converged** after" "modulus scale **" "## The paper's findings" \
  "| finding | calibrated (predicted) | as stated |" "## UCS (Fig. 9), both sets" \
  "| UCS (MPa) | ucs_K2.5 |" "fitted (seed 42)" "| UCS (MPa) | ucs_K1 |" \
  "## Triaxial (Fig. 10), both sets" "## Mohr–Coulomb envelope" "K = 2.5 closer to the lab UCS" \
  "triaxial peak deviator rises with σ3" "failure plane within 45° ± 15° (triaxial_15MPa_K2.5" \
  "UCS failure mode (classified, not scored" "one seed: scatter not measured" "CPU time" \
  "grain radius ratio" "## Tensile strength (Brazilian disc" "## Every run: calibrated" \
  "## Every run: as stated"; do
  grep -qF "$want" "$report" || fail "report.md lacks: $want"
done
rows=$(grep -cE '^\| (as_stated|calibrated)/runs/(ucs_K|triaxial_|brazilian_)' "$report")
[ "$rows" -eq 24 ] || fail "$rows run rows in report.md, want 24"
# every row's status is ok or an explicit no-peak mark, never empty
bad=$(grep -E '^\| (as_stated|calibrated)/runs/' "$report" | grep -vE '\| ok \|$|\*\*no peak\*\*' || true)
[ -z "$bad" ] || fail "rows without a status: $bad"
for png in fig9a_ucs.png fig9b_strains.png fig10_5MPa.png fig10_20MPa.png; do
  [ -s "$out/$png" ] || fail "missing $png"
  grep -qF "($png)" "$report" || fail "report.md does not show $png"
done
# the numbers in the tables are the runs' own
for set in as_stated calibrated; do
  peak=$(python3 -c "import json;print('%.1f'%json.load(open('$out/$set/runs/ucs_K2.5/summary.json'))['results']['peak_axial_stress_mpa'])")
  grep -qE "^\| $set/runs/ucs_K2.5 \| 42 \| 2.5 \| 0 \| $peak \|" "$report" ||
    fail "$set ucs_K2.5 row does not show $peak MPa"
done
echo "reproduce_small: ok (UCS K = 2.5 calibrated $peak MPa)"
