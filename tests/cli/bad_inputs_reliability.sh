#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/bad_inputs_reliability.sh — the bad-input cases of issue 22 (tests/cli/bad_inputs.sh,
# part "reliability"): a separate CTest entry so that the ASan suite can leave them to the
# Release one (label `slow`). Usage: bad_inputs_reliability.sh ARENITE SOURCE_DIR
exec bash "$(dirname "$0")/bad_inputs.sh" "$1" "$2" reliability
