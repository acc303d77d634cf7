#!/usr/bin/env bash
# The timing-dependent suites (ROS 2 over DDS between processes, MuJoCo in the loop) run N times
# in a row beside a CPU load (one busy process per core by default), to show that what they
# assert does not depend on the timing of a shared machine:
#   scripts/soak.sh [N [LOAD_PROCESSES]]     (defaults: 20 runs, one busy process per core)
# Prints one line per run and a closing "N passed, N failed" line; exits non-zero if any failed.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RUNS="${1:-20}"
LOAD="${2:-$(nproc 2>/dev/null || echo 2)}"
PY="${SOAK_PYTHON:-$ROOT/.venv/bin/python}"
LOGS="${SOAK_LOGS:-${TMPDIR:-/tmp}/kinstack-soak}"  # each failing run's whole output
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-58}" KINSTACK_REQUIRE_TEST_DEPS=1
cd "$ROOT"
pids=()
for ((i = 0; i < LOAD; i++)); do (while :; do :; done) & pids+=($!); done
trap 'kill "${pids[@]}" 2>/dev/null' EXIT
passed=0 failed=0
for ((k = 1; k <= RUNS; k++)); do
  start=$SECONDS
  if out=$("$PY" -m pytest -q -n "$(nproc)" --dist loadgroup -p no:cacheprovider \
      tests/python/test_ros2.py tests/python/test_mujoco.py 2>&1); then
    passed=$((passed + 1)); verdict=passed
  else
    failed=$((failed + 1)); verdict=FAILED
    printf '%s\n' "$out" | grep -E "^(FAILED|ERROR)" | sed 's/^/    /'
    mkdir -p "$LOGS" && printf '%s\n' "$out" > "$LOGS/run_$k.txt" && echo "    (the run's output: $LOGS/run_$k.txt)"
  fi
  echo "run $k/$RUNS: $verdict in $((SECONDS - start)) s ($(printf '%s\n' "$out" | tail -n 1))"
done
echo "soak: $RUNS runs of test_ros2.py and test_mujoco.py beside $LOAD busy processes"
echo "$passed passed, $failed failed"
((failed == 0))
