#!/usr/bin/env bash
# Usage: bench/yade/run.sh DIR STEPS
# YADE on the saved Arenite specimen DIR (arenite sample ... --out DIR): exports it
# (export_specimen.py, Debian's python3 with the arenite module), builds the same clumps,
# bonds and platens in YADE (clumped_ucs.py, yade -j1), times STEPS steps after 100 untimed
# ones and prints as its last line
#   yade particle_steps_per_s=<grain-steps/s> spheres_per_s=<sphere-steps/s> grains=<N> spheres=<n> steps=<S> threads=1
# Knobs pass through the environment: CLUMPED_DT (arenite | pwave | seconds),
# CLUMPED_WARMUP, CLUMPED_DISCRETIZATION; YADE_THREADS (default 1); KEEP_NPZ=path keeps
# the exported arrays.
set -euo pipefail
if [ $# -ne 2 ]; then
  sed -n '2,11p' "$0" >&2
  exit 2
fi
DIR=$1
STEPS=$2
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
# the module of this checkout's build, unless arenite is importable already
if ! /usr/bin/python3 -c "import arenite" 2>/dev/null; then
  export PYTHONPATH="$REPO/build/release/python${PYTHONPATH:+:$PYTHONPATH}"
fi
TMPD=$(mktemp -d)
trap 'rm -rf "$TMPD"' EXIT
NPZ=${KEEP_NPZ:-$TMPD/specimen.npz}
/usr/bin/python3 "$HERE/export_specimen.py" "$DIR" "$NPZ"
( cd "$TMPD" && CLUMPED_NPZ="$NPZ" CLUMPED_STEPS="$STEPS" \
    yade -j"${YADE_THREADS:-1}" -n -x "$HERE/clumped_ucs.py" ) > "$TMPD/log" 2>&1 \
  || { cat "$TMPD/log" >&2; exit 1; }
grep '^CLUMPED' "$TMPD/log"
grep '^yade particle_steps_per_s=' "$TMPD/log"
