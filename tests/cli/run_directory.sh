#!/usr/bin/env bash
# ctest-labels: slow  (minutes under the sanitizers: `make asan` leaves it out)
# tests/cli/run_directory.sh — one owner per run directory, and nothing of an old run mixed
# into a new one (issue 22, defects 1, 2, 7, 10 and 13):
#   - a second `arenite run` or `arenite resume` on a directory another process is writing is
#     refused (exit 2, naming the holder), and the first run's outputs are those of a run
#     that was alone;
#   - `--out` onto a previous run is refused (exit 2, its files untouched) unless --overwrite,
#     which removes that run's files (not the user's own) before the new run, which then
#     resumes from its own checkpoints;
#   - a write failure mid-run (a file size limit standing in for a full disk) names the last
#     good checkpoint and the resume command, and that resume ends as the straight run;
#   - resume rebuilds a missing or empty curve.csv from the checkpoint (defect 7);
#   - a staging folder a killed `arenite lab` left is removed by the next one (defect 13).
# Small lattice runs (150 grains requested, one thread). Usage: run_directory.sh ARENITE SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fail() { echo "FAIL: $*" >&2; exit 1; }

args=(--threads 1 --set sample.packing=lattice --set sample.grains=150 --set output.plots=false
  --set output.checkpoint_every_steps=5000 --set output.checkpoints_kept=10)
ucs=$src/examples/ucs.toml

# wait_for_lock DIR PID: until DIR's lock file exists (the run holding it must still be going)
wait_for_lock() {
  for _ in $(seq 1 3000); do
    [ -e "$1/.arenite.lock" ] && return 0
    kill -0 "$2" 2>/dev/null || fail "the process ended before it locked $1"
    sleep 0.01
  done
  fail "no lock in $1 after 30 s"
}

"$bin" run "$ucs" "${args[@]}" --out "$work/ref" >/dev/null 2>&1 || fail "the reference run failed"
[ ! -e "$work/ref/.arenite.lock" ] || fail "a finished run left its lock file behind"

# 1. two runs into one directory
"$bin" run "$ucs" "${args[@]}" --out "$work/a" >/dev/null 2>&1 &
pid=$!
wait_for_lock "$work/a" $pid
"$bin" run "$ucs" "${args[@]}" --set sample.grains=300 --out "$work/a" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "a second run on a busy directory exited $rc, expected 2"
grep -q "in use by another arenite process (pid $pid, arenite run" "$work/err" ||
  fail "the refusal does not name the holder: $(cat "$work/err")"
wait $pid || fail "the first run failed after the second was refused"
cmp -s "$work/a/curve.csv" "$work/ref/curve.csv" || fail "curve.csv of the first run is not the straight run's"
echo "ok: a second run on a busy directory refused: $(head -c 120 "$work/err")"

# 2. two resumes of one directory (from the first checkpoint, so that the first one lasts)
first=$(ls "$work/a/checkpoints" | sort -t- -k2 -n | head -1)
for f in "$work/a/checkpoints"/*; do [ "$(basename "$f")" = "$first" ] || rm "$f"; done
"$bin" resume "$work/a" >/dev/null 2>&1 &
pid=$!
wait_for_lock "$work/a" $pid
"$bin" resume "$work/a" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "a second resume exited $rc, expected 2"
grep -q "in use by another arenite process (pid $pid, arenite resume" "$work/err" ||
  fail "the refused resume does not name the holder: $(cat "$work/err")"
wait $pid || fail "the first resume failed"
cmp -s "$work/a/curve.csv" "$work/ref/curve.csv" || fail "curve.csv after the resume is not the straight run's"
echo "ok: a second resume refused"

# 3. --out onto a previous run: refused, untouched; --overwrite replaces it
cp "$work/a/summary.json" "$work/summary.before"
"$bin" run "$ucs" "${args[@]}" --set sample.grains=300 --out "$work/a" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || fail "--out onto a previous run exited $rc, expected 2"
for w in "already holds a run" "arenite resume $work/a" "--overwrite"; do
  grep -qF -- "$w" "$work/err" || fail "the refusal lacks '$w': $(cat "$work/err")"
done
cmp -s "$work/a/summary.json" "$work/summary.before" || fail "a refused run changed the old summary"
echo "ok: --out onto a previous run refused: $(head -c 120 "$work/err")"
touch "$work/a/vtk/grains_9999.vtu" "$work/a/checkpoints/ckpt-99999999.arck" "$work/a/my-notes.txt"
"$bin" run "$ucs" "${args[@]}" --overwrite --out "$work/a" >/dev/null 2>&1 || fail "the --overwrite run failed"
[ ! -e "$work/a/vtk/grains_9999.vtu" ] || fail "--overwrite kept an old VTK frame"
[ ! -e "$work/a/checkpoints/ckpt-99999999.arck" ] || fail "--overwrite kept an old checkpoint"
[ -e "$work/a/my-notes.txt" ] || fail "--overwrite removed a file that is not the run's"
cmp -s "$work/a/curve.csv" "$work/ref/curve.csv" || fail "curve.csv after --overwrite is not the straight run's"
"$bin" resume "$work/a" >/dev/null 2>&1 || fail "resume after --overwrite failed"
cmp -s "$work/a/curve.csv" "$work/ref/curve.csv" || fail "resume after --overwrite changed curve.csv"
echo "ok: --overwrite removes the old run's files only"

# 4. a write failure mid-run: the message names the last good checkpoint and the resume
mapfile -t sizes < <(ls "$work/ref/checkpoints" | sort -t- -k2 -n | while read -r f; do stat -c %s "$work/ref/checkpoints/$f"; done)
limit=
for s in "${sizes[@]:1}"; do [ "$s" -gt "${sizes[0]}" ] && { limit=$(((sizes[0] + s) / 2 / 1024)); break; }; done
[ -n "$limit" ] || fail "no checkpoint larger than the first: cannot place the file size limit"
(trap '' XFSZ; ulimit -f "$limit"; exec "$bin" run "$ucs" "${args[@]}" --out "$work/full") >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 1 ] || fail "a run whose checkpoint cannot be written exited $rc, expected 1"
last=$(sed -n 's/^  last good checkpoint: //p' "$work/err")
[ -n "$last" ] && [ -f "$last" ] || fail "the message names no existing last good checkpoint: $(cat "$work/err")"
grep -qF "arenite resume $work/full" "$work/err" || fail "the message lacks the resume command: $(cat "$work/err")"
"$bin" resume "$work/full" >/dev/null 2>&1 || fail "resume after the write failure failed"
cmp -s "$work/full/curve.csv" "$work/ref/curve.csv" || fail "curve.csv after the write failure and resume is not the straight run's"
echo "ok: a write failure names $(basename "$last") and the resume command"
# 5. resume with curve.csv missing or empty (exited 0 with a curve that lacked its first
# rows): the curve is rebuilt from the checkpoint, and says so
cp -r "$work/ref" "$work/lost"
rm "$work/lost/curve.csv"
first=$(ls "$work/lost/checkpoints" | sort -t- -k2 -n | head -1)
for f in "$work/lost/checkpoints"/*; do [ "$(basename "$f")" = "$first" ] || rm "$f"; done
"$bin" resume "$work/lost" >/dev/null 2>"$work/err" || fail "resume without curve.csv failed: $(cat "$work/err")"
grep -q "curve.csv rebuilt from the checkpoint (it was missing)" "$work/err" || fail "resume did not say it rebuilt curve.csv"
cmp -s "$work/lost/curve.csv" "$work/ref/curve.csv" || fail "the rebuilt curve.csv is not the straight run's"
cp -r "$work/ref" "$work/emptied"
: >"$work/emptied/curve.csv"
"$bin" resume "$work/emptied" >/dev/null 2>"$work/err" || fail "resume with an empty curve.csv failed"
grep -q "curve.csv rebuilt" "$work/err" || fail "resume did not say it rebuilt the empty curve.csv"
cmp -s "$work/emptied/curve.csv" "$work/ref/curve.csv" || fail "the rebuilt (empty) curve.csv is not the straight run's"
echo "ok: resume rebuilds a missing or empty curve.csv from the checkpoint"

# 6. a killed `arenite lab` left .OUT.partial-PID behind for good: the next one removes it
sh -c 'exit 0' &
dead=$!
wait $dead
mkdir -p "$work/.lab.partial-$dead"
"$bin" lab "$src/examples/lab/lab.toml" --out "$work/lab" >/dev/null 2>&1 || fail "arenite lab failed"
[ ! -e "$work/.lab.partial-$dead" ] || fail "a dead lab run's staging folder was left in place"
echo "ok: a stale lab staging folder is removed"
echo "run_directory: all cases passed"
