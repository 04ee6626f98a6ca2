#!/usr/bin/env bash
# The main job: the paper's sandstone study (UCS, triaxial at 5–20 MPa and the Brazilian
# disc, K = 2.5 and K = 1; Table 1 as stated and calibrated on the K = 2.5 UCS) on a coarse
# specimen and one seed, then the lab-data reduction example. Prints where the
# reports are.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/arenite
out=${ARENITE_DEMO_OUT:-results/demo}
mkdir -p "$out"
"$bin" reproduce --quick --out "$out/reproduce"
"$bin" lab examples/lab/lab.toml --out "$out/lab" >/dev/null
echo
echo "demo: the study's report is $out/reproduce/report.md (plots in $out/reproduce/)"
echo "demo: the lab-data reduction example is $out/lab/lab-report.md"
