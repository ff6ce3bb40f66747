#!/usr/bin/env bash
# Runs a sweep in chunks: every case that results/NAME does not hold yet, one
# after the other, each kept in results/NAME (result.json and analysis.csv) as
# soon as it finishes, then the summary of all kept cases in results/NAME.
# Run it again after an interruption: finished cases are skipped and the
# interrupted one continues from its checkpoint if its scratch folder is still
# there. Snapshots and maps stay in the scratch folder (default out/study/NAME);
# FEATHER_EXE names another feather binary than target/release/feather.
#
#   scripts/run_study.sh SWEEP NAME [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-}
name=${2:-}
threads=${3:-2}
[ -f "$sweep" ] && [ -n "$name" ] || {
    echo "usage: $0 SWEEP NAME [THREADS]"
    exit 2
}
exe=${FEATHER_EXE:-target/release/feather}
[ -x "$exe" ] || cargo build --release -p feather-verify
scratch=${FEATHER_STUDY_SCRATCH:-out/study/$name}
dest=results/$name
mkdir -p "$scratch" "$dest"
"$exe" sweep "$sweep" --emit-jobs "$scratch/jobs.txt" --out "$scratch"
cases=$(sed -n "s/.* --case '\([^']*\)'.*/\1/p" "$scratch/jobs.txt")
total=$(echo "$cases" | wc -l)
k=0
for case in $cases; do
    k=$((k + 1))
    if [ -f "$dest/$case/result.json" ]; then
        continue
    fi
    echo "case $k of $total: $case"
    "$exe" sweep "$sweep" --case "$case" --out "$scratch" --threads "$threads" --resume
    mkdir -p "$dest/$case"
    cp "$scratch/$case/result.json" "$scratch/$case/analysis.csv" "$dest/$case/"
done
"$exe" sweep "$sweep" --summarize --out "$dest" > /dev/null
echo "all $total cases of $sweep are in $dest"
