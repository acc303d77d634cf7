#!/usr/bin/env bash
# Quick start, command 1: install what is missing, then run the main job: the flagship
# scenario (plots and summary in out/flagship/).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/bootstrap.sh"
cd "$ROOT"
exec "$ROOT/.venv/bin/kinstack" run flagship --out "$ROOT/out/flagship" --animation "$@"
