#!/usr/bin/env bash
# The documentation site: getting started, conventions, the controller and every task, the
# Python API (docstrings), scenarios and their reference, the C++ API (header comments) and the
# experiments, built with Sphinx into build/docs (open build/docs/index.html). Warnings are
# errors, so a broken docstring or include fails the build (CI runs this).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/bootstrap.sh"
cd "$ROOT"
PY="$ROOT/.venv/bin/python"
if ! "$PY" -c "import sphinx, myst_parser" 2>/dev/null; then
  echo "[docs] installing sphinx and myst-parser"
  # (pip's "WARNING: Location ... is ignored" lines about this machine's index setup are dropped, as bootstrap.sh does)
  DOCS_REQS="$("$PY" -c 'import tomllib; print(" ".join(tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["docs"]))')"
  # shellcheck disable=SC2086
  "$PY" -m pip install -q --disable-pip-version-check $DOCS_REQS 2>&1 | { grep -v "^WARNING: Location" || true; }
  "$PY" -c "import sphinx, myst_parser"  # fails loudly if the install did
fi
"$PY" -m sphinx -E -W --keep-going -q -b html docs/site build/docs
echo "[docs] wrote build/docs/index.html"
