#!/usr/bin/env bash
# Installs what kinstack needs, and only what is missing, so that it is quick
# when everything is there:
#   1. Debian packages (apt-get; as root, or through sudo),
#   2. a virtual environment in .venv (Debian's Python refuses system-wide pip, PEP 668),
#   3. the Python dependencies and the project itself (rebuilt only when its sources change).
# Usage: scripts/bootstrap.sh [--test]   (--test adds the test-only dependencies)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
WITH_TEST=0
[[ "${1:-}" == "--test" ]] && WITH_TEST=1

APT_PACKAGES=(g++ make cmake git python3 python3-dev python3-venv python3-pip
              libeigen3-dev liborocos-kdl-dev liburdfdom-dev libgtest-dev)
# Test-only: the cross build of kinstack::core for 64-bit ARM and the emulator that runs it.
# The browser test of the viewer: headless Chromium and its WebDriver. ccache and Ninja:
# the test command compiles kinstack::core once for the extension, build/cpp and the firmware test.
# The ROS 2 tests run their nodes in a network namespace of their own (ip, from iproute2).
[[ $WITH_TEST == 1 ]] && APT_PACKAGES+=(g++-aarch64-linux-gnu qemu-user chromium chromium-driver ccache ninja-build iproute2)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[bootstrap] installing Debian packages: ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# With the test tools, the extension's build compiles through ccache too (see scripts/test.sh).
# The compiler by one name (g++) in every build: the name is part of ccache's key.
if [[ $WITH_TEST == 1 ]] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}" CXX="${CXX:-g++}"
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"  # (relative paths in the key: see scripts/test.sh)
fi

PY="$ROOT/.venv/bin/python"
if [[ ! -x "$PY" ]]; then
  echo "[bootstrap] creating the virtual environment .venv"
  python3 -m venv "$ROOT/.venv"
fi

# pip's own exit status decides; its output is filtered down to progress lines: the packages it
# collects and installs and, while kinstack builds, scikit-build-core's stages and the build's
# "[12/40] Building CXX object ..." lines (a first build compiles for several minutes on two
# cores). On failure the end of the log is shown.
pip_progress() {
  local rc=0 log
  log="$(mktemp)"
  set +e  # pip's status, not the filter's (grep finds no line to show when everything is installed)
  "$PY" -m pip install -v --disable-pip-version-check "$@" 2>&1 | tee "$log" \
    | grep --line-buffered -E "^(Collecting|Installing collected|Successfully installed)|^ *\*\*\* |\[ *[0-9]+(%|/[0-9]+)\] (Building|Linking)" \
    | sed -u -E 's/^ */  /'
  rc=${PIPESTATUS[0]}
  set -e
  if ((rc)); then tail -n 60 "$log" >&2; echo "[bootstrap] pip install failed (exit $rc): $*" >&2; rm -f "$log"; return "$rc"; fi
  rm -f "$log"
}

# Dependencies, as pyproject.toml lists them (the build system's, the project's and, with
# --test, the "test" extra's): reinstalled only when those lists change.
# shellcheck disable=SC2016
REQS="$(python3 -c '
import sys, tomllib
p = tomllib.load(open("pyproject.toml", "rb"))
reqs = p["build-system"]["requires"] + p["project"]["dependencies"]
if sys.argv[1] == "1":
    reqs += p["project"]["optional-dependencies"]["test"]
print(" ".join(reqs))' "$WITH_TEST")"
REQ_STAMP="$ROOT/.venv/.kinstack-reqs"
have_reqs() {  # every requirement of $REQS was installed by an earlier run (one per line in the stamp)
  [[ -f "$REQ_STAMP" ]] || return 1
  local r
  for r in $REQS; do grep -qxF "$r" "$REQ_STAMP" || return 1; done
}
if ! have_reqs; then
  echo "[bootstrap] installing Python packages: $REQS"
  # shellcheck disable=SC2086
  pip_progress $REQS
  "$PY" -c "import numpy, pybind11, scikit_build_core" # fails loudly if the install did
  printf '%s\n' $REQS >> "$REQ_STAMP"
fi

# The project: rebuilt only when a source file changed (tracked or new).
hash_sources() {
  git ls-files -z --cached --others --exclude-standard -- CMakeLists.txt pyproject.toml cmake cpp python urdf scenarios \
    | while IFS= read -r -d '' f; do [[ -f "$f" ]] && sha1sum "$f"; done | sha1sum | cut -d' ' -f1
}
SRC_HASH="$(hash_sources 2>/dev/null || echo unknown)"
PROJ_STAMP="$ROOT/.venv/.kinstack-build"
if [[ ! -f "$PROJ_STAMP" ]] || [[ "$(cat "$PROJ_STAMP")" != "$SRC_HASH" ]] || ! "$PY" -c "import kinstack" 2>/dev/null; then
  echo "[bootstrap] building and installing kinstack into .venv (C++ core and bindings: about 4 minutes on 2 cores the first time, less after)"
  pip_progress --no-build-isolation --no-deps "$ROOT"
  "$PY" -c "import kinstack"
  echo "$SRC_HASH" > "$PROJ_STAMP"
fi
