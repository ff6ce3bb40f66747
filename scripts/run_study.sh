#!/usr/bin/env bash
# Runs a sweep in chunks: every case that results/NAME does not hold yet,
# JOBS at a time (default 1) on THREADS threads each (default 2), each kept in
# results/NAME as soon as it finishes (`feather sweep --keep`: result.json,
# analysis.csv and, for the montage's cases, a coarse comparison map), then the
# summary, montage and structure plot of all kept cases in results/NAME. Run it again after an
# interruption: finished cases are skipped and an interrupted one continues
# from its checkpoint if its scratch folder is still there. Snapshots and maps
# stay in the scratch folder (default out/study/NAME); FEATHER_EXE names
# another feather binary than target/release/feather. Every case reads SWEEP
# again: leave it unchanged while the study runs. A failed case is not kept,
# and the script then stops with an error after the other cases.
# FEATHER_STUDY_ONLY, a grep pattern, runs only the cases whose names match it
# (`strength-0_`: the controls).
#
#   scripts/run_study.sh SWEEP NAME [JOBS [THREADS]]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-}
name=${2:-}
jobs=${3:-1}
threads=${4:-2}
[ -f "$sweep" ] && [ -n "$name" ] || {
    echo "usage: $0 SWEEP NAME [JOBS [THREADS]]"
    exit 2
}
exe=${FEATHER_EXE:-target/release/feather}
[ -x "$exe" ] || cargo build --release -p feather-verify
scratch=${FEATHER_STUDY_SCRATCH:-out/study/$name}
dest=results/$name
mkdir -p "$scratch" "$dest"
"$exe" sweep "$sweep" --emit-jobs "$scratch/jobs.txt" --out "$scratch"
cases=$(sed -n "s/.* --case '\([^']*\)'.*/\1/p" "$scratch/jobs.txt")
missing=$(for case in $cases; do [ -f "$dest/$case/result.json" ] || echo "$case"; done |
    grep -e "${FEATHER_STUDY_ONLY:-}" || true)
echo "$(echo "$cases" | wc -w) cases, $(echo "$missing" | wc -w) to run"
run_case() {
    "$exe" sweep "$sweep" --case "$1" --out "$scratch" --threads "$threads" --resume &&
        "$exe" sweep "$sweep" --case "$1" --out "$scratch" --keep "$dest"
}
export -f run_case
export exe sweep scratch threads dest
[ -z "$missing" ] || echo "$missing" | xargs -P "$jobs" -I{} bash -c 'run_case {}'
"$exe" sweep "$sweep" --summarize --out "$dest" > /dev/null
echo "all cases of $sweep are in $dest"
