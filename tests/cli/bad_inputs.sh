#!/usr/bin/env bash
# tests/cli/bad_inputs.sh — the bad-input suite: every case is refused with exit code 2, a
# message that names what is wrong (the file or option, and the allowed values where there
# are any), and no output left behind (the --out directory is never created; a resumed run
# directory gains no summary). Cases span run/sample/lab/material configurations, --set
# overrides, CSV files (lab data, a user's lab curve), saved specimens and checkpoints.
# PART "reliability" (tests/cli/bad_inputs_reliability.sh) runs instead the cases of issue
# 22 (bad --out, devices and FIFOs, absurd values, wrong specimen shapes, a curve without a
# peak, ...): they run in Release only (label `slow`), the sanitizers would make them minutes.
# Usage: bad_inputs.sh ARENITE SOURCE_DIR [PART]
set -uo pipefail
bin=$1
src=$2
part=${3:-base}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
cases=0
failures=0

# expect_bad NAME 'substring' [more substrings...] -- command args... (use $OUT as --out)
expect_bad() {
  local name=$1
  shift
  local wants=()
  while [ "$1" != "--" ]; do wants+=("$1"); shift; done
  shift
  cases=$((cases + 1))
  local out=$work/out-$cases
  local args=()
  for a in "$@"; do args+=("${a//\$OUT/$out}"); done
  timeout 60 "$bin" "${args[@]}" >"$work/stdout" 2>"$work/stderr" </dev/null
  local rc=$?  # 124: it hung (a FIFO read without end)
  local ok=1
  if [ $rc -ne 2 ]; then echo "FAIL [$name]: exit code $rc, expected 2"; ok=0; fi
  for w in "${wants[@]}"; do
    if ! grep -qF -- "$w" "$work/stderr"; then echo "FAIL [$name]: message lacks '$w'"; ok=0; fi
  done
  if [ -e "$out" ]; then echo "FAIL [$name]: output directory $out was created"; ok=0; fi
  if [ $ok -eq 1 ]; then
    echo "ok [$name]: $(head -c 160 "$work/stderr" | tr '\n' ' ')"
  else
    sed 's/^/    | /' "$work/stderr"
    failures=$((failures + 1))
  fi
}

ucs=$src/examples/ucs.toml
cp -r "$src/examples" "$work/ex"
ex=$work/ex

if [ "$part" = base ]; then
# --- run configuration: keys, types, ranges (each names file:line:col or the --set) ---
expect_bad "unknown key, did you mean" "stiffnes_ratio" "did you mean 'stiffness_ratio'" -- run "$ucs" --set material.stiffnes_ratio=2 --out '$OUT'
expect_bad "unknown section" "tset" -- run "$ucs" --set tset.type=ucs --out '$OUT'
expect_bad "wrong type" "sample.grains" "integer" -- run "$ucs" --set sample.grains='"many"' --out '$OUT'
expect_bad "negative modulus" "contact_modulus_gpa" "allowed" -- run "$ucs" --set material.contact_modulus_gpa=-18.6 --out '$OUT'
expect_bad "porosity >= 1" "porosity" "allowed" -- run "$ucs" --set material.porosity=1.2 --out '$OUT'
expect_bad "friction < 0" "friction_coefficient" "allowed" -- run "$ucs" --set material.friction_coefficient=-0.1 --out '$OUT'
expect_bad "strength SD < 0" "bond_normal_strength_sd_mpa" "allowed" -- run "$ucs" --set material.bond_normal_strength_sd_mpa=-1 --out '$OUT'
expect_bad "bond friction angle 90" "bond_friction_angle_deg" "allowed" -- run "$ucs" --set material.bond_friction_angle_deg=90 --out '$OUT'
expect_bad "bond moment contribution 1.5" "bond_moment_contribution" "allowed" -- run "$ucs" --set material.bond_moment_contribution=1.5 --out '$OUT'
printf '[material]\nbond_friction_angle_deg = -5.0\n[test]\ntype = "ucs"\n' >"$work/bondphi.toml"
expect_bad "bond friction angle < 0 in a file" "bondphi.toml:2" "bond_friction_angle_deg" -- run "$work/bondphi.toml" --out '$OUT'
printf '[material]\nbond_moment_contribution = -0.5\n[test]\ntype = "ucs"\n' >"$work/bondmcf.toml"
expect_bad "bond moment contribution < 0 in a file" "bondmcf.toml:2" "bond_moment_contribution" -- run "$work/bondmcf.toml" --out '$OUT'
expect_bad "brazilian: grip layer 0" "grip_layer_diameters" "allowed" -- run "$src/examples/brazilian.toml" --set test.grip_layer_diameters=0 --out '$OUT'
expect_bad "direct tension: confinement" "confining_pressure_mpa" "no confinement" -- run "$src/examples/direct-tension.toml" --set test.confining_pressure_mpa=5 --out '$OUT'
expect_bad "brazilian: a cylinder geometry" "sample.geometry" "brazilian" -- run "$src/examples/brazilian.toml" --set sample.geometry='"cylinder"' --out '$OUT'
expect_bad "zero grains" "sample.grains" "allowed" -- run "$ucs" --set sample.grains=0 --out '$OUT'
expect_bad "confining pressure < 0" "confining_pressure_mpa" "allowed" -- run "$ucs" --set test.confining_pressure_mpa=-5 --out '$OUT'
expect_bad "UCS with confinement" "a UCS test has no confinement" -- run "$ucs" --set test.confining_pressure_mpa=5 --out '$OUT'
expect_bad "triaxial without confinement" "needs test.confining_pressure_mpa > 0" -- run "$ucs" --set test.type=triaxial --out '$OUT'
expect_bad "unknown test type, did you mean" "ucss" "did you mean \"ucs\"" -- run "$ucs" --set test.type=ucss --out '$OUT'
expect_bad "checkpoints_kept = 0" "checkpoints_kept" "allowed" -- run "$ucs" --set output.checkpoints_kept=0 --out '$OUT'
expect_bad "engine value out of range" "engine.timestep_safety" "allowed" -- run "$ucs" --set engine.timestep_safety=50 --out '$OUT'
expect_bad "key in the wrong section" "unknown key 'local_damping' in [engine]" -- run "$ucs" --set engine.local_damping=0.7 --out '$OUT'
expect_bad "override without =" "material.porosity" -- run "$ucs" --set material.porosity --out '$OUT'
printf '[material]\nfile = "materials/niger-delta-sandstone.toml"\n[test]\ntype = "ucs\n' >"$work/syntax.toml"
cp -r "$src/examples/materials" "$work/materials"
expect_bad "TOML syntax error" "syntax.toml:4" -- run "$work/syntax.toml" --out '$OUT'
printf '[test]\ntype = "ucs"\ntype = "triaxial"\n' >"$work/dupkey.toml"
expect_bad "duplicate key" "dupkey.toml:3" -- run "$work/dupkey.toml" --out '$OUT'
printf '[material]\nfile = "no-such-material.toml"\n[test]\ntype = "ucs"\n' >"$work/noinclude.toml"
expect_bad "missing included material file" "no-such-material.toml" -- run "$work/noinclude.toml" --out '$OUT'
expect_bad "missing config file" "no-such.toml" -- run "$work/no-such.toml" --out '$OUT'
printf '[sample]\ngrains = 300\n[test]\ntype = "ucs"\nstop_stress_fraction = 0\n' >"$work/range.toml"
expect_bad "several problems at once" "range.toml:5" "stop_stress_fraction" -- run "$work/range.toml" --set sample.grains=-1 --out '$OUT'
expect_bad "resource guard" "exceeds this machine" "--force" -- run "$ucs" --set sample.grains=100000000 --out '$OUT'
expect_bad "missing specimen directory" "no-such-specimen" -- run "$ucs" --specimen "$work/no-such-specimen" --out '$OUT'
mkdir -p "$work/badspec" && printf 'not a specimen' >"$work/badspec/specimen.bin"
expect_bad "corrupt specimen file" "specimen.bin" -- run "$ucs" --specimen "$work/badspec" --out '$OUT'

# --- a user's lab curve (CSV) ---
expect_bad "lab curve missing" "no-such-curve.csv" -- run "$ucs" --lab-curve "$work/no-such-curve.csv" --out '$OUT'
printf 'axial_stress_mpa,axial_strain\n1,0.001\n2,0.002\n3,0.003\n' >"$work/curve-nocol.csv"
expect_bad "lab curve missing column" "curve-nocol.csv" "lateral_strain" -- run "$ucs" --lab-curve "$work/curve-nocol.csv" --out '$OUT'
printf 'axial_stress_mpa,axial_strain,lateral_strain\n1,0.001,-0.0002\n2,abc,-0.0004\n3,0.003,-0.0006\n' >"$work/curve-text.csv"
expect_bad "lab curve non-numeric cell" "curve-text.csv" "abc" -- run "$ucs" --lab-curve "$work/curve-text.csv" --out '$OUT'

# --- arenite sample ---
expect_bad "sample: unreachable porosity" "target_porosity" -- sample "$src/examples/sample.toml" --set sample.target_porosity=0.05 --out '$OUT'
expect_bad "sample: unreachable coordination" "coordination" -- sample "$src/examples/sample.toml" --set sample.target_coordination_number=14 --out '$OUT'

expect_bad "sample: resource guard" "exceeds this machine" "--force" -- sample "$src/examples/sample.toml" --set sample.grains=50000000 --out '$OUT'

# --- arenite calibrate ---
expect_bad "calibrate: unknown key" "grainz" "did you mean" -- check "$src/examples/calibrate.toml" --set calibration.grainz=300

# --- arenite lab: CSV data ---
sed -i 's/^step,load_fraction,retardation_perp_nm,/step,load_fraction,retardation_perpendicular_nm,/' "$ex/lab/psa_load_steps.csv"
expect_bad "lab: PSA CSV column misnamed" "psa_load_steps.csv" "retardation_perp_nm" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/psa_load_steps.csv" "$ex/lab/psa_load_steps.csv"
sed -i '0,/^3,0.15,14.80,7.70/s//3,0.15,14.80/' "$ex/lab/psa_load_steps.csv"
expect_bad "lab: ragged CSV row" "psa_load_steps.csv" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/psa_load_steps.csv" "$ex/lab/psa_load_steps.csv"
expect_bad "lab: --set on a repeated section" "repeated section" -- lab "$ex/lab/lab.toml" --set ultrasound.sample.p_transit_time_us=-28 --out '$OUT'
sed 's/^p_transit_time_us = 27.50/p_transit_time_us = -27.50/' "$src/examples/lab/lab.toml" >"$ex/lab/negative.toml"
expect_bad "lab: negative transit time" "negative.toml:" "p_transit_time_us" -- lab "$ex/lab/negative.toml" --out '$OUT'
expect_bad "lab: unknown key" "stiffness_ratio_sorce" -- lab "$ex/lab/lab.toml" --set lab.stiffness_ratio_sorce=auto --out '$OUT'

# --- arenite check: the same refusals, nothing run ---
expect_bad "check: range" "porosity" -- check "$ucs" --set material.porosity=1.5
expect_bad "check: material file" "stiffness_ratio" -- check "$src/examples/materials/niger-delta-sandstone.toml" --set material.stiffness_ratio=-2

# --- checkpoints (arenite resume) ---
mkdir -p "$work/norun"
expect_bad "resume: no checkpoints" "no checkpoint in" -- resume "$work/norun"
expect_bad "resume: not a directory" "not a run directory" -- resume "$work/does-not-exist"
mkdir -p "$work/run1/checkpoints"
printf 'ARENITE-CKPT' >"$work/run1/checkpoints/ckpt-100.arck"
expect_bad "resume: truncated checkpoint" "no valid checkpoint" "ckpt-100.arck" "truncated" -- resume "$work/run1"
mkdir -p "$work/run2/checkpoints"
head -c 4096 /dev/urandom >"$work/run2/checkpoints/ckpt-200.arck"
expect_bad "resume: not a checkpoint" "ckpt-200.arck" "not an Arenite checkpoint" -- resume "$work/run2"
# a real checkpoint with one flipped bit
"$bin" run "$ucs" --set sample.packing=lattice --set sample.grains=60 --set output.vtk=false --set output.plots=false --out "$work/real" >/dev/null 2>&1 ||
  { echo "FAIL: could not make a real run for the checkpoint cases"; exit 1; }
ck=$(ls "$work/real/checkpoints" | head -1)
mkdir -p "$work/run3/checkpoints"
/usr/bin/python3 -c "
import sys; b=bytearray(open(sys.argv[1],'rb').read()); b[len(b)//2]^=0x10; open(sys.argv[2],'wb').write(b)" \
  "$work/real/checkpoints/$ck" "$work/run3/checkpoints/$ck"
expect_bad "resume: flipped bit" "$ck" "checksum" -- resume "$work/run3"
[ ! -e "$work/run3/summary.json" ] || { echo "FAIL: a refused resume wrote a summary"; failures=$((failures + 1)); }
fi

if [ "$part" = reliability ]; then
# --- issue 22 (reliability, round two) ---
L150=(--threads 1 --set sample.packing=lattice --set sample.grains=150)
"$bin" run "$ucs" "${L150[@]}" --set output.vtk=false --set output.plots=false --out "$work/real" >/dev/null 2>&1 ||
  { echo "FAIL: could not make a real run for the previous-run case"; exit 1; }
printf 'axial_stress_mpa,axial_strain\n1,0.001\n2,0.002\n3,0.003\n' >"$work/curve-nocol.csv"
# 2. --out onto a previous run (the real run above): refused, nothing of it changed
cp "$work/real/curve.csv" "$work/real-curve.before"
expect_bad "run: --out onto a previous run" "already holds a run" "arenite resume" "--overwrite" -- run "$ucs" "${L150[@]}" --out "$work/real"
cmp -s "$work/real/curve.csv" "$work/real-curve.before" || { echo "FAIL: a refused run changed the previous run's curve.csv"; failures=$((failures + 1)); }
# 3. arenite lab: a compression curve that stops before failure (the first 20 rows)
head -23 "$src/examples/lab/ucs_curve.csv" >"$ex/lab/ucs_curve.csv"
expect_bad "lab: curve without a peak" "ucs_curve.csv" "no peak" "lower bound" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/ucs_curve.csv" "$ex/lab/ucs_curve.csv"
# 4. a specimen of the wrong shape for the test
"$bin" sample "$src/examples/sample.toml" --set sample.grains=150 --set sample.geometry='"brazilian"' --no-skeleton-check --threads 1 --out "$work/disc" >/dev/null 2>&1 ||
  { echo "FAIL: could not build a Brazilian disc"; failures=$((failures + 1)); }
expect_bad "run: UCS on a Brazilian disc" "Brazilian disc" "needs a cylinder" -- run "$ucs" --specimen "$work/disc" --threads 1 --out '$OUT'
"$bin" sample "$src/examples/sample.toml" --set sample.grains=150 --set sample.geometry='"vnotch"' --set sample.target_coordination_number=7.5 --no-skeleton-check --threads 1 --out "$work/vblock" >/dev/null 2>&1 ||
  { echo "FAIL: could not build a V-notch block"; failures=$((failures + 1)); }
expect_bad "run: triaxial on a V-notch block" "V-notch block" "needs a cylinder" -- run "$src/examples/triaxial.toml" --specimen "$work/vblock" --threads 1 --out '$OUT'
# 10. a bad --out, refused before any work (exit 2, not 1 after the specimen is built)
touch "$work/a-file"
expect_bad "run: --out is a file" "a-file" "not a directory" -- run "$ucs" "${L150[@]}" --out "$work/a-file"
expect_bad "run: --out /dev/null" "/dev/null" "not a directory" -- run "$ucs" "${L150[@]}" --out /dev/null
expect_bad "run: --out empty" "--out is empty" -- run "$ucs" "${L150[@]}" --out ""
expect_bad "run: --out under a file" "a-file" "cannot be created" -- run "$ucs" "${L150[@]}" --out "$work/a-file/run"
mkdir -p "$work/read-only" && chmod a-w "$work/read-only"
if [ "$(id -u)" -ne 0 ]; then  # root writes anywhere but a read-only file system
  expect_bad "run: --out not writable" "read-only" "Permission denied" -- run "$ucs" "${L150[@]}" --out "$work/read-only/run"
fi
expect_bad "sample: --out is a file" "a-file" "not a directory" -- sample "$src/examples/sample.toml" --out "$work/a-file"
expect_bad "lab: --out under a file" "a-file" "cannot be created" -- lab "$ex/lab/lab.toml" --out "$work/a-file/lab"

# 5. inputs that are not regular files, or far too large (were read without end: 1.75 GB in
# 4 s from /dev/zero; a FIFO blocked forever; check said "no such file")
mkfifo "$work/fifo.toml"
expect_bad "run: config is /dev/zero" "/dev/zero" "not a regular file" -- run /dev/zero --out '$OUT'
expect_bad "run: config is a FIFO" "fifo.toml" "not a regular file" -- run "$work/fifo.toml" --out '$OUT'
expect_bad "sample: config is /dev/zero" "/dev/zero" "not a regular file" -- sample /dev/zero --out '$OUT'
expect_bad "calibrate: config is /dev/zero" "/dev/zero" "not a regular file" -- calibrate /dev/zero --out '$OUT'
expect_bad "check: config is a FIFO" "fifo.toml" "not a regular file" -- check "$work/fifo.toml"
expect_bad "run: lab curve is a FIFO" "fifo.toml" "not a regular file" -- run "$ucs" --lab-curve "$work/fifo.toml" --out '$OUT'
mkdir -p "$work/zero-specimen" && ln -s /dev/zero "$work/zero-specimen/specimen.bin"
expect_bad "run: specimen.bin is /dev/zero" "specimen.bin" "not a regular file" -- run "$ucs" --specimen "$work/zero-specimen" --out '$OUT'
{ cat "$ucs"; printf '# padding\n'; } >"$work/huge.toml" && truncate -s 17M "$work/huge.toml"
expect_bad "run: config of 17 MB" "huge.toml" "more than the 16 MB" -- run "$work/huge.toml" --out '$OUT'

# 6 and 12. physically absurd but formerly allowed values (the run never ended and ignored
# SIGTERM, or exited 0 with a "peak" of 0 MPa): refused by range, the range in the message
expect_bad "run: density 1e-300" "grain_density_kg_m3" "allowed: 100 <= value" -- run "$ucs" --set material.grain_density_kg_m3=1e-300 --out '$OUT'
expect_bad "run: rate 1e-300" "axial_strain_rate_per_s" "allowed: 0 for the automatic rate, or 1e-06" -- run "$ucs" --set test.axial_strain_rate_per_s=1e-300 --out '$OUT'
expect_bad "run: time-step safety 1e-300" "timestep_safety" "allowed: 0.01 <= value" -- run "$ucs" --set engine.timestep_safety=1e-300 --out '$OUT'
expect_bad "run: bond strength 1e-300" "bond_normal_strength_mean_mpa" "allowed: 0.001 <= value" -- run "$ucs" --set material.bond_normal_strength_mean_mpa=1e-300 --out '$OUT'
expect_bad "run: contact modulus 1e-300" "contact_modulus_gpa" "allowed: 0.001 <= value" -- run "$ucs" --set material.contact_modulus_gpa=1e-300 --out '$OUT'
sed -i 's/^1,0.05,/1,5,/' "$ex/lab/psa_load_steps.csv"
expect_bad "lab: load fraction 5" "psa_load_steps.csv" "load_fraction" "from 0 to 1" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/psa_load_steps.csv" "$ex/lab/psa_load_steps.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $3 = 0 } { print }' "$src/examples/lab/ucs_curve.csv" >"$ex/lab/ucs_curve.csv"
expect_bad "lab: dead lateral gauge" "ucs_curve.csv" "lateral_strain is 0 in every row" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/ucs_curve.csv" "$ex/lab/ucs_curve.csv"
# 12. a 3-step photo-stress fit (K0 in [-8.5, 13.2]) no longer "agrees" with ultrasound: it
# runs (exit 0) and says inconclusive in the summary, the report and a note
if "$bin" lab "$ex/lab/lab.toml" --set photo_stress.fit_load_fraction_max=0.15 --out "$work/lab3" >"$work/stdout" 2>&1 &&
  grep -q "inconclusive" "$work/stdout" && grep -q "INCONCLUSIVE" "$work/lab3/lab-report.md" &&
  /usr/bin/python3 -c "import json,sys; a=json.load(open(sys.argv[1]))['psa']['agreement_with_ultrasound']; sys.exit(0 if a['conclusive'] is False and a['agree'] is False else 1)" "$work/lab3/lab-summary.json"; then
  echo "ok [lab: 3-step PSA fit is inconclusive, not an agreement]"
else
  echo "FAIL [lab: 3-step PSA fit]: not flagged inconclusive"; sed 's/^/    | /' "$work/stdout"; failures=$((failures + 1))
fi

# 8. a 40 KB table header: arenite check overflowed its stack in a regex (exit 139)
/usr/bin/python3 -c "print('[' + 'a' * 40000 + ']')" >"$work/long-header.toml"
expect_bad "check: 40 KB table header" "long-header.toml" "cannot tell which command" -- check "$work/long-header.toml"
# 11. paths pasted into TOML are quoted (a backslash or a quote changed them), and messages
# in the user's words instead of internal ones
mkdir -p "$work/q\"uo\\te" && cp "$work/curve-nocol.csv" "$work/q\"uo\\te/"
expect_bad "run: lab-curve path with a quote and a backslash" "q\"uo\\te/curve-nocol.csv" "lateral_strain" -- run "$ucs" --lab-curve "$work/q\"uo\\te/curve-nocol.csv" --out '$OUT'
tr '\n' '\r' <"$src/examples/lab/ucs_curve.csv" >"$ex/lab/ucs_curve.csv"
expect_bad "lab: CR-only line endings" "ucs_curve.csv" "CR only" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/ucs_curve.csv" "$ex/lab/ucs_curve.csv"
sed -i '0,/^1,0.05,5.19/s//1,0.05,1e300/' "$ex/lab/psa_load_steps.csv"
expect_bad "lab: a 1e300 cell" "psa_load_steps.csv" "retardation_perp_nm" "beyond any measured value" -- lab "$ex/lab/lab.toml" --out '$OUT'
cp "$src/examples/lab/psa_load_steps.csv" "$ex/lab/psa_load_steps.csv"
expect_bad "run: integer 2^63" "sample.grains" "too large for an integer" -- run "$ucs" --set sample.grains=9223372036854775808 --out '$OUT'

fi

echo "$cases bad-input cases ($part), $failures failed"
[ $cases -ge "$([ "$part" = base ] && echo 30 || echo 13)" ] || { echo "FAIL: too few cases"; exit 1; }
[ $failures -eq 0 ]
