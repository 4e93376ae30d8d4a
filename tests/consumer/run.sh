#!/usr/bin/env bash
# Consumer packaging test: install unirelo into a temporary prefix, then build and run a tiny
# project against it with find_package, and another through add_subdirectory.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -S "$src" -B "$work/lib" -DUNIRELO_BUILD_TESTS=OFF -DUNIRELO_BUILD_EXAMPLES=OFF \
      -DUNIRELO_BUILD_BENCHMARKS=OFF -DCMAKE_INSTALL_PREFIX="$work/prefix" >/dev/null
cmake --install "$work/lib" >/dev/null
test -f "$work/prefix/include/unirelo/unirelo.hpp"
cmake -S "$src/tests/consumer/find_package" -B "$work/fp" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/fp" >/dev/null
"$work/fp/consumer"
cmake -S "$src/tests/consumer/subdirectory" -B "$work/sd" -DUNIRELO_SOURCE_DIR="$src" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/sd" >/dev/null
"$work/sd/consumer"
echo "consumer tests passed"
