#!/usr/bin/env bash
# Quick start, command 2: install what is missing, then run every test:
# the C++ suite (ctest, in build/cpp) and the Python suite (pytest).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
START=$SECONDS
elapsed() { local s=$((SECONDS - START)); printf '%dm %02ds' $((s / 60)) $((s % 60)); }
bash "$ROOT/scripts/bootstrap.sh" --test
echo "[test] installed what was missing ($(elapsed))"
cd "$ROOT"
JOBS="$(nproc 2>/dev/null || echo 2)"

echo "[test] C++: configure, build, ctest"
cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release >/dev/null
echo "[test] building the C++ suite (about 3 minutes on 2 cores the first time; the log: build/cpp/build.log)"
if ! cmake --build build/cpp -j "$JOBS" > build/cpp/build.log 2>&1; then
  tail -n 60 build/cpp/build.log >&2
  echo "[test] the C++ build failed (build/cpp/build.log)" >&2
  exit 1
fi
(cd build/cpp && ctest --output-on-failure -j "$JOBS")
echo "[test] C++ done ($(elapsed))"

echo "[test] Python: pytest"
status=0
"$ROOT/.venv/bin/python" -m pytest "$@" || status=$?
echo "[test] Python done ($(elapsed) in all)"
exit $status
