#!/usr/bin/env bash
# The whole check: set-up, native cargo tests, the wasm build, the native = wasm determinism test
# (Node) and the browser tests (both backends). Prints one closing line "N passed, N failed" and
# exits non-zero on any failure.
set -uo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
mkdir -p test-artifacts
LOG=test-artifacts/logs
mkdir -p "$LOG"
fail_stage=""

# The first-paneling figure: five fresh loads per backend, median (about a minute in all; set
# PANELING_FIRST_RUNS=1 for a quicker run). The stress test (10 000 panels, one backend) adds
# about 3.5 minutes; PANELING_STRESS_PANELS picks another size.
export PANELING_FIRST_RUNS="${PANELING_FIRST_RUNS:-5}"

bash scripts/setup.sh || { echo "setup failed"; echo "0 passed, 1 failed"; exit 1; }

cargo test 2>&1 | tee "$LOG/cargo-test.log"
cargo_rc=${PIPESTATUS[0]}
cargo_pass=$(grep -Eo 'test result: [a-zA-Z]+\. [0-9]+ passed' "$LOG/cargo-test.log" | awk '{s+=$4} END {print s+0}')
cargo_fail=$(grep -Eo '[0-9]+ failed' "$LOG/cargo-test.log" | awk '{s+=$1} END {print s+0}')
if [ "$cargo_rc" != 0 ] && [ "$cargo_fail" = 0 ]; then cargo_fail=1; fail_stage="cargo test (build)"; fi

bash scripts/build.sh 2>&1 | tee "$LOG/build.log"
build_rc=${PIPESTATUS[0]}
web_pass=0; web_fail=0
if [ "$build_rc" = 0 ]; then
  node --test --test-concurrency=1 --test-reporter=spec tests/node/*.test.mjs tests/browser/*.test.mjs 2>&1 | tee "$LOG/browser.log"
  node_rc=${PIPESTATUS[0]}
  web_pass=$(grep -E '^ℹ pass [0-9]+' "$LOG/browser.log" | awk '{print $3}' | tail -1)
  web_fail=$(grep -E '^ℹ fail [0-9]+' "$LOG/browser.log" | awk '{print $3}' | tail -1)
  web_pass=${web_pass:-0}; web_fail=${web_fail:-0}
  if [ "$node_rc" != 0 ] && [ "$web_fail" = 0 ]; then web_fail=1; fi
else
  web_fail=1; fail_stage="npm run build"
fi

passed=$((cargo_pass + web_pass)); failed=$((cargo_fail + web_fail))
echo "cargo: $cargo_pass passed, $cargo_fail failed; browser: $web_pass passed, $web_fail failed${fail_stage:+ ($fail_stage failed)}"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
