#!/usr/bin/env bash
# The C++ test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in its own build
# folder (build/asan). Any report fails the run (-fno-sanitize-recover, halt_on_error).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/bootstrap.sh
JOBS="$(nproc 2>/dev/null || echo 2)"
echo "[sanitize] configure, build and run ctest with -fsanitize=address,undefined"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKINSTACK_SANITIZE=ON -DKINSTACK_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build/asan -j "$JOBS" >/dev/null
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
(cd build/asan && ctest --output-on-failure -j "$JOBS")
