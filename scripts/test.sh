#!/usr/bin/env bash
# Set up, build and run every test (CTest). .ci/run calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir "${RELIEF_BUILD_DIR:-build}" --output-on-failure -j"$(nproc)" --timeout 900
# The Python module, installed as the README says, against the command built above.
bash scripts/test_python.sh
