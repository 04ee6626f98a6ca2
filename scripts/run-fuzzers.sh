#!/usr/bin/env bash
# Runs every libFuzzer binary build/fuzz/fuzz_<name> for FUZZ_SECONDS (default 60) on a
# scratch copy of its seed corpus fuzz/corpus/<name>/ (the repository is not modified) and
# fails if any of them finds a crash, leak, timeout or sanitizer error. Crash inputs are
# kept in build/fuzz-artifacts/<binary>/ to become regression tests.
#   FUZZ_SECONDS=300 bash scripts/run-fuzzers.sh        # longer runs
#   FUZZ_BUILD_DIR=/path bash scripts/run-fuzzers.sh    # another build directory
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${FUZZ_BUILD_DIR:-$root/build/fuzz}
seconds=${FUZZ_SECONDS:-60}
artifacts_root=$root/build/fuzz-artifacts
# Any undefined behaviour is a finding, with a stack to show where.
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

mapfile -t binaries < <(find "$build" -maxdepth 1 -type f -name 'fuzz_*' -perm -u+x 2>/dev/null | sort)
if [ ${#binaries[@]} -eq 0 ]; then
  echo "run-fuzzers: no fuzz_* binaries in $build" >&2
  echo "run-fuzzers: build them with: cmake --preset fuzz && cmake --build --preset fuzz" >&2
  exit 1
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/arenite-fuzz.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

failed=()
for bin in "${binaries[@]}"; do
  name=$(basename "$bin")
  short=${name#fuzz_}
  work=$scratch/$short
  mkdir -p "$work/corpus" "$work/artifacts"
  seeds=$root/fuzz/corpus/$short
  if [ -d "$seeds" ]; then
    cp -R "$seeds/." "$work/corpus/"
  else
    echo "run-fuzzers: warning: no seed corpus $seeds for $name" >&2
  fi
  extra=()
  if [ -f "$root/fuzz/$short.dict" ]; then extra+=("-dict=$root/fuzz/$short.dict"); fi
  seeds_count=$(find "$work/corpus" -type f | wc -l)
  echo "run-fuzzers: $name for ${seconds}s on $seeds_count seed inputs"
  status=0
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" "${extra[@]}" "$work/corpus" \
    >"$work/log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  corpus_after=$(find "$work/corpus" -type f | wc -l)
  if [ "$status" -ne 0 ] || [ -n "$(ls -A "$work/artifacts")" ]; then
    echo "run-fuzzers: FAILED $name (exit $status) after ${runs:-?} runs" >&2
    tail -n 60 "$work/log" >&2
    mkdir -p "$artifacts_root/$name"
    cp -R "$work/artifacts/." "$artifacts_root/$name/" 2>/dev/null || true
    cp "$work/log" "$artifacts_root/$name/log.txt"
    echo "run-fuzzers: inputs and log kept in $artifacts_root/$name/" >&2
    failed+=("$name")
  else
    echo "run-fuzzers: ok $name: ${runs:-?} runs, corpus $seeds_count -> $corpus_after inputs"
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzzers: ${#failed[@]} fuzzer(s) failed: ${failed[*]}" >&2
  exit 1
fi
echo "run-fuzzers: all ${#binaries[@]} fuzzers ran ${seconds}s each without a finding"
