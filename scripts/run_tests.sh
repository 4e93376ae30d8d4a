#!/usr/bin/env bash
# The README's test command: install dependencies, build everything (Release, warnings as errors on
# our code), run the whole test suite (library, consumer packaging, simulation, trainer, evaluator).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNIRELO_WERROR=ON >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)" "$@"
