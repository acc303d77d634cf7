#!/usr/bin/env bash
# Regenerates the type stubs of the extension, python/kinstack/_core/*.pyi, from
# the module installed in .venv (tests/python/test_stubs.py checks they match).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$(mktemp -d)"
"$ROOT/.venv/bin/pybind11-stubgen" kinstack._core --numpy-array-use-type-var -o "$OUT" >/dev/null
rm -rf "$ROOT/python/kinstack/_core" "$ROOT/python/kinstack/_core.pyi"
cp -r "$OUT/kinstack/_core" "$ROOT/python/kinstack/_core"
rm -rf "$OUT"
echo "wrote python/kinstack/_core/*.pyi"
