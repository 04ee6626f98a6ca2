#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/reproduce_small.sh — `arenite reproduce` end to end on a tiny builder specimen
# (150 grains in a 12 x 24 mm cylinder, porosity 0.28: the smallest the builder packs in
# seconds): twelve runs (the ten compression runs and two Brazilian discs), every one
# with its summary; report.md with the findings section, both
# tables, the Mohr–Coulomb lines and the figures; progress lines; and --set outside
# sample.* refused with exit 2 before anything is built.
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

out=$work/study
"$bin" reproduce --grains 150 --set sample.diameter_mm=12 --set sample.height_mm=24 \
  --set sample.target_porosity=0.28 --set sample.target_coordination_number=7 --out "$out" \
  >"$work/log" 2>&1
rc=$?
[ $rc -eq 0 ] || { tail -30 "$work/log"; fail "reproduce exited $rc"; }
grep -q "12/12 done" "$work/log" || fail "no '12/12 done' progress line"
n=$(ls "$out"/runs/*/summary.json | wc -l)
[ "$n" -eq 12 ] || fail "$n summaries, want 12"
report=$out/report.md
for want in "## The paper's findings, checked on these runs" "## UCS against the paper" \
  "## Triaxial (Fig. 10)" "## Mohr–Coulomb envelope" "UCS (K = 2.5) within 125 MPa ± 20 %" \
  "triaxial peak deviator rises with σ3" "CPU time" "grain radius ratio" \
  "## Tensile strength (Brazilian disc" "K = 2.5: tensile strength 2P/(πDt)" "UCS / tensile strength"; do
  grep -qF "$want" "$report" || fail "report.md lacks: $want"
done
rows=$(grep -cE '^\| (ucs_K|triaxial_)' "$report")
[ "$rows" -eq 10 ] || fail "$rows run rows in report.md, want 10"
# every row's status is ok or an explicit no-peak mark, never empty
bad=$(grep -E '^\| (ucs_K|triaxial_)' "$report" | grep -vE '\| ok \|$|\*\*no peak\*\*' || true)
[ -z "$bad" ] || fail "rows without a status: $bad"
for png in fig9a_ucs.png fig9b_strains.png fig10_5MPa.png fig10_20MPa.png; do
  [ -s "$out/$png" ] || fail "missing $png"
  grep -qF "($png)" "$report" || fail "report.md does not show $png"
done
# the numbers in the table are the runs' own
peak=$(python3 -c "import json;print('%.1f'%json.load(open('$out/runs/ucs_K2.5/summary.json'))['results']['peak_axial_stress_mpa'])")
grep -qE "^\| ucs_K2.5 \| 2.5 \| $peak \|" "$report" || fail "ucs_K2.5 row does not show $peak MPa"
echo "reproduce_small: ok (UCS K = 2.5 $peak MPa)"
