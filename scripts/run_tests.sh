#!/usr/bin/env bash
# The README's test command: install dependencies, build everything (Release, warnings as errors on
# our code), run the whole test suite (library, consumer packaging, simulation, trainer, evaluator).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
BUILD=${BUILD_DIR:-build}
# Every part on, explicitly: build/ may already hold the main job's configuration (tests,
# benchmarks off), and CMake would keep those cached values.
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNIRELO_WERROR=ON \
      -DUNIRELO_BUILD_TESTS=ON -DUNIRELO_BUILD_EXAMPLES=ON -DUNIRELO_BUILD_BENCHMARKS=ON \
      -DUNIRELO_EXAMPLE_PARTS="motion;sim;trainer;eval" >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
ctest --test-dir "$BUILD" --output-on-failure --no-tests=error -j"$(nproc)" "$@"
