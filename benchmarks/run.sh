#!/usr/bin/env bash
# Runs every benchmark in one go and writes benchmarks/RESULTS.md and the scaling plots:
#   bash benchmarks/run.sh
# Installs what it needs: Google Benchmark (Debian's libbenchmark-dev), the peers (pip install .[bench]).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/bootstrap.sh
if ! dpkg-query -W -f='${Status}' libbenchmark-dev 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libbenchmark-dev >/dev/null
fi
.venv/bin/python -m pip install -q --disable-pip-version-check pin-pink placo daqp qpsolvers pin mink 2>&1 | grep -v "^WARNING: Location" || true
# mink-warp 0.1.0 needs the mujoco-warp of MuJoCo 3.8 (it reads Data.xmat, which mujoco-warp 4 no
# longer has), kinstack's plant MuJoCo 4: mink-warp gets an environment of its own.
if [[ ! -x .venv-mink-warp/bin/python ]]; then python3 -m venv .venv-mink-warp; fi
.venv-mink-warp/bin/python -m pip install -q --disable-pip-version-check "mink-warp==0.1.0" "mujoco==3.8.1" \
  "mujoco-warp==3.8.1" warp-lang numpy 2> warp-lang numpy cmeel example-robot-data 2>&11 | grep -v "^WARNING: Location" || true
cmake -S . -B build/bench -DCMAKE_BUILD_TYPE=Release -DKINSTACK_BUILD_BENCHMARKS=ON -DKINSTACK_BUILD_TESTS=OFF \
  -DKINSTACK_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build/bench -j "$(nproc)" >/dev/null
build/bench/benchmarks/bench_cycle --json benchmarks/cpp_results.json --benchmark_repetitions=3 \
  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
build/bench/benchmarks/bench_worst_case --cycles 1000000 --json benchmarks/worst_case_results.json
build/bench/benchmarks/bench_hqp --cycles 100000 --json benchmarks/hqp_cpp_results.json
# One BLAS thread: numpy's OpenBLAS threads otherwise keep spinning between calls on the
# second of this machine's two cores, competing with whatever is being measured.
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_python.py --out benchmarks/python_results.json
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hqp.py --out benchmarks/hqp_results.json
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_simulator.py
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweep.py
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mujoco.py
# The ROS 2 node in a network namespace of its own (only loopback), as its tests run.
ip netns add kinstack-bench 2>/dev/null || true
ip netns exec kinstack-bench ip link set lo up
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 ip netns exec kinstack-bench .venv/bin/python benchmarks/bench_ros2.py
ip netns delete kinstack-bench
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_batch.py
.venv/bin/python benchmarks/report.py
