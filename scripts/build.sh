#!/usr/bin/env bash
# Configures and builds libspine in ./build: Release flags without NDEBUG
# (see CMakeLists.txt), warnings as errors. Both README commands build through
# this one configuration, so the second command rebuilds nothing.
# Usage: scripts/build.sh [extra cmake args]
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIBSPINE_WERROR=ON "${launcher[@]}" "$@" \
  > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j "$(nproc)" >> build.log 2>&1 || { tail -n 60 build.log; exit 1; }
echo "build: ok (log in build.log)"
