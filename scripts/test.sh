#!/usr/bin/env bash
# Quick start, command 2: install what is missing, then run every test:
# the C++ suite (ctest, in build/cpp) and the Python suite (pytest, on every core).
#   scripts/test.sh [pytest arguments]   everything (what CI runs)
#   scripts/test.sh --quick [...]        while working: leaves out the slow integration tests
#                                        (builds, the ARM cross build, Ray, the browser, fuzzing, ROS 2:
#                                        the markers of pyproject.toml, ctest's label "slow")
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
QUICK=0
[[ "${1:-}" == "--quick" ]] && { QUICK=1; shift; }
SLOW_CTEST=()
SLOW_PYTEST=()
((QUICK)) && SLOW_CTEST=(-LE slow) && SLOW_PYTEST=(-m "not slow")
START=$SECONDS
elapsed() { local s=$((SECONDS - START)); printf '%dm %02ds' $((s / 60)) $((s % 60)); }
bash "$ROOT/scripts/bootstrap.sh" --test
echo "[test] installed what was missing ($(elapsed))"
# Every CMake build here (the extension's, build/cpp, the firmware test's) compiles through
# ccache with Ninja, as scikit-build-core builds the extension: kinstack::core's sources then
# have one command line in all three and compile once (a first run's 3 builds of the core: 1).
# CMake reads both variables from the environment for a new build folder (3.17 and newer).
command -v ccache >/dev/null && export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"
# Paths inside the repository enter ccache's key relative to the build folder, so that another
# clone on the same machine (CI's) reuses what this one compiled (build/cpp and the extension's
# build/python-* are at the same depth, so they share the core's objects too).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
command -v ninja >/dev/null && export CMAKE_GENERATOR="${CMAKE_GENERATOR:-Ninja}"
export CXX="${CXX:-g++}"  # the compiler's name is part of ccache's key: g++, as bootstrap builds the extension
cd "$ROOT"
JOBS="$(nproc 2>/dev/null || echo 2)"
# ROS 2 traffic stays on this machine: the ROS 2 tests run their nodes in a network namespace
# with only loopback and a domain per test worker (tests/python/ros2_bench.py); anything else
# that starts a ROS 2 participant gets the LOCALHOST range and a domain of the test run's own.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-59}"

echo "[test] C++: configure, build, ctest"
# The in-tree examples are left out: installed_package_example builds them against the installed
# package, as their users do.
cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DKINSTACK_BUILD_TESTS=ON -DKINSTACK_BUILD_EXAMPLES=OFF >/dev/null
echo "[test] building the C++ suite (about 3 minutes on 2 cores the first time; the log: build/cpp/build.log)"
if ! cmake --build build/cpp -j "$JOBS" > build/cpp/build.log 2>&1; then
  tail -n 60 build/cpp/build.log >&2
  echo "[test] the C++ build failed (build/cpp/build.log)" >&2
  exit 1
fi
(cd build/cpp && ctest --output-on-failure -j "$JOBS" "${SLOW_CTEST[@]}")
echo "[test] C++ done ($(elapsed))"

echo "[test] Python: pytest"
status=0
# pytest-xdist, one worker per core; tests that must not overlap share a group (conftest.py).
# --durations: the 20 slowest tests, so that a slow run (CI's is cold) says where its time went.
"$ROOT/.venv/bin/python" -m pytest -n "$JOBS" --dist loadgroup --durations=20 "${SLOW_PYTEST[@]}" "$@" || status=$?
echo "[test] Python done ($(elapsed) in all)"
exit $status
