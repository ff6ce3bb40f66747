#!/usr/bin/env bash
# Instruction count of the hot loops (set-up and three SPH steps on 20 000
# particles, one thread) under callgrind, against a committed baseline. Machine
# noise cannot move it; a code or compiler change can.
#
#   scripts/callgrind_check.sh           check against benchmarks/callgrind_baseline.txt
#   scripts/callgrind_check.sh update    write the current count as the new baseline
#   scripts/callgrind_check.sh count     print the current count alone
#
# Exit 1 when the count grew by more than the baseline's tolerance. A different
# rustc than the baseline's skips the check with a message (counts differ
# between compiler versions).
set -euo pipefail
cd "$(dirname "$0")/.."
baseline=benchmarks/callgrind_baseline.txt
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)"; exit 1; }
# --workspace: the feature set of `cargo test --workspace --release`, so a tested build is reused.
cargo build --release -q --workspace --example workload
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" target/release/examples/workload >/dev/null 2>"$work/log"
count=$(awk '/^(summary|totals):/ {print $2; exit}' "$work/callgrind.out")
rustc_version=$(rustc --version)
if [ "${1:-check}" = count ]; then
  echo "$count"
  exit 0
fi
if [ "${1:-check}" = update ]; then
  printf 'instructions %s\ntolerance 0.02\nrustc %s\n' "$count" "$rustc_version" > "$baseline"
  echo "baseline: $count instructions ($rustc_version)"
  exit 0
fi
base=$(awk '$1 == "instructions" {print $2}' "$baseline")
tolerance=$(awk '$1 == "tolerance" {print $2}' "$baseline")
base_rustc=$(sed -n 's/^rustc //p' "$baseline")
if [ "$base_rustc" != "$rustc_version" ]; then
  echo "callgrind check skipped: baseline is from '$base_rustc', this is '$rustc_version' (run: $0 update)"
  exit 0
fi
awk -v c="$count" -v b="$base" -v t="$tolerance" 'BEGIN {
  change = (c - b) / b
  printf "instructions: %d (baseline %d, change %+.2f%%, tolerance %.1f%%)\n", c, b, 100 * change, 100 * t
  if (change > t) { print "regression: the hot loops execute more instructions than the baseline"; exit 1 }
  if (change < -t) { print "faster than the baseline: update it with scripts/callgrind_check.sh update" }
}'
