#!/usr/bin/env bash
# The C++ test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in its own build
# folder (build/asan). Any report fails the run (-fno-sanitize-recover, halt_on_error).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/bootstrap.sh
JOBS="$(nproc 2>/dev/null || echo 2)"
START=$SECONDS
elapsed() { local s=$((SECONDS - START)); printf '%dm %02ds' $((s / 60)) $((s % 60)); }
echo "[sanitize] configure, build and run ctest with -fsanitize=address,undefined"
# One build folder for the C++ tests and the Python extension: the sanitized core compiles once.
# -O1 -g1, as the AddressSanitizer documentation advises: UBSan's checks make GCC's -O2 several
# times slower to compile (recursive_solver.cpp: 283 s at -O2 -g, 95 s at -O1 -g1, on 2 cores),
# and line tables are all a report's stack trace needs.
PY="$ROOT/.venv/bin/python"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DKINSTACK_SANITIZE=ON -DKINSTACK_BUILD_EXAMPLES=OFF -DKINSTACK_BUILD_TESTS=ON -DKINSTACK_BUILD_PYTHON=ON \
  -DPython_EXECUTABLE="$PY" -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)" >/dev/null
echo "[sanitize] building (about 8 minutes on 2 cores the first time; the log: build/asan/build.log)"
if ! cmake --build build/asan -j "$JOBS" > build/asan/build.log 2>&1; then
  tail -n 60 build/asan/build.log >&2
  echo "[sanitize] the sanitized build failed (build/asan/build.log)" >&2
  exit 1
fi
echo "[sanitize] built ($(elapsed))"
(cd build/asan && ctest --output-on-failure -j "$JOBS")
echo "[sanitize] ctest done ($(elapsed))"

# The fuzz targets on their seeds (urdf/, scenarios/, tests/fuzz/seeds/) and 2,000 structure-aware
# mutants each, against the Python extension built with the same sanitizers and loaded into an
# uninstrumented Python with the sanitizer runtimes preloaded. tests/fuzz/replay.py drives them
# without libFuzzer, whose coverage hooks GCC's ASan runtime takes over (the coverage-guided runs
# are in the test suite). CPython keeps objects to the end on purpose, so leak detection is off
# here (it stays on for ctest above).
echo "[sanitize] fuzz targets on their seeds and mutants, extension built with -fsanitize=address,undefined"
STAGE="$ROOT/build/asan/stage"
rm -rf "$STAGE" && mkdir -p "$STAGE/kinstack/urdf" "$STAGE/kinstack/scenarios"
cp -r python/kinstack/. "$STAGE/kinstack/"
cp urdf/*.urdf "$STAGE/kinstack/urdf/" && cp scenarios/*.toml "$STAGE/kinstack/scenarios/"
cp build/asan/cpp/bindings/_core*.so "$STAGE/kinstack/"
RUNTIMES="$(g++ -print-file-name=libasan.so):$(g++ -print-file-name=libubsan.so)"
asan_python() {
  LD_PRELOAD="$RUNTIMES" PYTHONPATH="$STAGE" ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:strict_string_checks=1" "$PY" "$@"
}
asan_python -c "import kinstack._core as c, sys; assert c.__file__.startswith(sys.argv[1]), c.__file__" "$STAGE"
fuzz_target() {  # target name: its seeds and 2,000 mutants; output in build/asan/fuzz_<target>.log
  local target=$1 corpus
  corpus="$(mktemp -d)"
  case $target in
    urdf) cp urdf/*.urdf tests/fuzz/seeds/*.urdf "$corpus/" ;;
    scenario) cp scenarios/*.toml tests/fuzz/seeds/*.toml "$corpus/" ;;
    sweep) cp scenarios/sweeps/*.toml tests/fuzz/seeds/sweep_*.toml "$corpus/" ;;
  esac
  local rc=0
  asan_python tests/fuzz/replay.py "tests/fuzz/fuzz_$target.py" "$corpus" --runs 2000 --seed 1 \
    > "build/asan/fuzz_$target.log" 2>&1 || rc=$?
  rm -rf "$corpus"
  return $rc
}
# The three targets at once: each is one single-threaded Python process.
TARGETS=(urdf scenario sweep)
pids=()
for target in "${TARGETS[@]}"; do fuzz_target "$target" & pids+=($!); done
failed=0
for i in "${!TARGETS[@]}"; do
  target=${TARGETS[$i]}
  if wait "${pids[$i]}"; then
    grep -v "^INFO: Instrumenting" "build/asan/fuzz_$target.log" || true
  else
    failed=1
    echo "[sanitize] fuzz target $target failed (build/asan/fuzz_$target.log):" >&2
    cat "build/asan/fuzz_$target.log" >&2
  fi
done
((failed == 0)) || exit 1

echo "[sanitize] fuzz targets done ($(elapsed))"
echo "[sanitize] the simulator's, the saturation's and the MuJoCo plant's tests against the sanitized extension"
# The C++ closed loop writes into numpy arrays that Python allocates, and the MuJoCo plant's C++
# steps read and write MuJoCo's arrays through raw pointers: any write past a series' end, or a
# plant reading past its buffers, stops here. (The sweeps' worker processes and Ray are left out.)
asan_python -m pytest -q -p no:cacheprovider -n "$JOBS" --dist loadgroup tests/python/test_sim_plants.py tests/python/test_saturation.py \
  tests/python/test_mujoco.py -k "not blas_kernel and not sweep"
