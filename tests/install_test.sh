#!/usr/bin/env bash
# Installs the build into a temporary prefix, then builds and runs a separate
# project that uses find_package(libspine), and runs an installed tool.
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/spine-bend"
test -f "$work/prefix/share/libspine/stiffness/petit2004_table1.csv"
cmake -S "$source_dir/tests/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Debug > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
"$work/consumer/consumer" "$work/prefix/share/libspine/examples/example01"
# The installed tool finds its data beside bin/, not in the source tree.
mv "$work/prefix" "$work/moved"
"$work/moved/bin/spine-bend" "$work/moved/share/libspine/examples/example01" --side right \
  --out "$work/out" 2> "$work/bend.log"
test -f "$work/out/result.json"
echo "install test: ok"
