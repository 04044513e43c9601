#!/usr/bin/env bash
# The Python module as the README installs it: `pip install .` into a virtual environment
# (build-python/venv), then its pytest suite, which checks the module against the relief command
# that scripts/build.sh built. scripts/test.sh calls this after the C++ tests. Needs pip's index
# (scikit-build-core, nanobind, numpy, pytest) and nothing else from outside Debian.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${RELIEF_BUILD_DIR:-build}"
venv="$(realpath -m "${RELIEF_VENV:-build-python/venv}")"
[[ -x "$venv/bin/python" ]] || python3 -m venv "$venv"
# scikit-build-core builds with Ninja on every core; its build folder (build-python/) is kept
# between runs, so a second install rebuilds only what changed.
CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" "$venv/bin/pip" install --quiet --disable-pip-version-check ".[test]"
RELIEF_CLI="$PWD/$build/src/cli/relief" "$venv/bin/python" -m pytest -q tests/python
