#!/bin/sh
# Runs one fuzz target for a while, niced, one job: fuzz/run.sh <target> [seconds] [extra libFuzzer flags]
# New inputs go to fuzz/corpus-work/<target> (ignored by git); fuzz/corpus/<target> is the seed corpus.
set -e
cd "$(dirname "$0")/.."
t=$1; secs=${2:-600}; shift; [ $# -gt 0 ] && shift
case $t in
  solve_small) limits="-max_len=160 -timeout=5" ;;
  *) limits="-max_len=4096 -timeout=10" ;;
esac
mkdir -p fuzz/corpus-work/$t
RUSTC_BOOTSTRAP=1 CARGO_BUILD_JOBS=1 nice -n 19 cargo fuzz run -s none "$t" fuzz/corpus-work/$t fuzz/corpus/$t -- \
  -max_total_time=$secs -rss_limit_mb=2048 $limits -print_final_stats=1 "$@"
