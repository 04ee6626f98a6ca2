#!/usr/bin/env bash
# Usage: bench/yade/side_by_side.sh DIR STEPS
# Arenite and YADE on the same saved specimen DIR, one thread each, one after the other:
#   arenite bench --specimen DIR --steps STEPS --threads 1
#   bench/yade/run.sh DIR STEPS
# prints both last lines and the ratio of their grain-steps per second. ARENITE names the
# executable (default: this checkout's build/release/arenite, else arenite on PATH).
set -euo pipefail
if [ $# -ne 2 ]; then
  sed -n '2,7p' "$0" >&2
  exit 2
fi
DIR=$1
STEPS=$2
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
if [ -z "${ARENITE:-}" ]; then
  if [ -x "$REPO/build/release/arenite" ]; then ARENITE="$REPO/build/release/arenite"; else ARENITE=arenite; fi
fi
A=$("$ARENITE" bench --specimen "$DIR" --steps "$STEPS" --threads 1 | tee /dev/stderr | tail -1)
Y=$("$HERE/run.sh" "$DIR" "$STEPS" | tee /dev/stderr | tail -1)
echo "arenite $A"
echo "$Y"
python3 - "$A" "$Y" <<'PY'
import sys
val = lambda line: float(line.split("particle_steps_per_s=")[1].split()[0])
a, y = val(sys.argv[1]), val(sys.argv[2])
print("ratio arenite/yade (grain-steps per second, one thread each) = %.2f" % (a / y))
PY
