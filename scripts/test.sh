#!/usr/bin/env bash
# Quick start, command 2: install what is missing, then run every test:
# the C++ suite (ctest, in build/cpp) and the Python suite (pytest).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/bootstrap.sh" --test
cd "$ROOT"
JOBS="$(nproc 2>/dev/null || echo 2)"

echo "[test] C++: configure, build, ctest"
cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/cpp -j "$JOBS" >/dev/null
(cd build/cpp && ctest --output-on-failure -j "$JOBS")

echo "[test] Python: pytest"
"$ROOT/.venv/bin/python" -m pytest "$@"
