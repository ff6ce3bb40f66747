#!/usr/bin/env bash
# Criterion baselines of the hot-loop benches, and their history.
#
#   scripts/bench.sh save NAME      run the benches and save them as baseline NAME
#   scripts/bench.sh compare NAME   run the benches and compare with baseline NAME
#   scripts/bench.sh history        run the benches and the instruction count and append
#                                   them to results/bench_history.csv with the commit and machine
#
# FEATHER_BENCH_SIZES=10000,100000 limits the box sizes; extra arguments after
# NAME (after `history` for that verb) go to criterion (e.g. a filter such as 'force').
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: $0 save|compare NAME [criterion args] | $0 history [criterion args]"
action=${1:-}
[ -n "$action" ] || { echo "$usage"; exit 2; }
shift
bench() { cargo bench -p feather-benchmarks --bench kernels -- "$@"; }
case "$action" in
  save) [ $# -ge 1 ] || { echo "$usage"; exit 2; }; name=$1; shift; bench --save-baseline "$name" "$@" ;;
  compare) [ $# -ge 1 ] || { echo "$usage"; exit 2; }; name=$1; shift; bench --baseline "$name" "$@" ;;
  history)
    history=results/bench_history.csv
    commit=$(git rev-parse --short=12 HEAD)
    [ -z "$(git status --porcelain --untracked-files=no)" ] || commit="$commit-dirty"
    machine="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1 | tr -d ',') x $(nproc)"
    date=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    rustc_version=$(rustc --version | tr -d ',')
    # The count first: cargo bench rebuilds the workload example with the benches' feature set.
    instructions=$(scripts/callgrind_check.sh count)
    rm -rf target/criterion/*/*/*/history target/criterion/*/*/history
    bench --save-baseline history "$@"
    [ -f "$history" ] || echo "commit,date,machine,rustc,benchmark,value,unit" > "$history"
    {
      echo "$commit,$date,$machine,$rustc_version,instructions/workload,$instructions,instructions"
      python3 - "$commit,$date,$machine,$rustc_version" <<'PY'
import json, pathlib, sys
prefix = sys.argv[1]
for estimates in sorted(pathlib.Path("target/criterion").glob("**/history/estimates.json")):
    benchmark = json.loads((estimates.parent / "benchmark.json").read_text())["full_id"]
    median = json.loads(estimates.read_text())["median"]["point_estimate"]
    print(f"{prefix},{benchmark},{median:.1f},ns")
PY
    } >> "$history"
    echo "appended to $history:"
    grep -F "$commit,$date" "$history"
    ;;
  *) echo "$usage"; exit 2 ;;
esac
