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
# Every installed header compiles on its own with only the standard library
# and Eigen: nothing it includes, directly or not, comes from a private
# dependency (Ipopt, Simbody, nlohmann/json, PCL, CGAL, assimp, OSMesa,
# libpng, Boost, VTK), and no internal/ or testing/ header was installed.
include_dir="$work/prefix/include/libspine"
if find "$include_dir" -path '*/internal/*' -o -path '*/testing/*' | grep -q .; then
  echo "install test: internal or test-only headers installed:" >&2
  find "$include_dir" -path '*/internal/*' -o -path '*/testing/*' >&2
  exit 1
fi
mkdir -p "$work/headers"
check_header() {  # $1: header path relative to $include_dir
  local dep="$work/headers/$(echo "$1" | tr '/' '_').d"
  if ! echo "#include \"$1\"" | "${CXX:-c++}" -std=c++17 -fsyntax-only -x c++ - \
      -I"$include_dir" -isystem /usr/include/eigen3 -MD -MF "$dep" -MT x 2> "$dep.log"; then
    echo "install test: $1 does not compile on its own:" >&2
    cat "$dep.log" >&2
    return 1
  fi
  if tr ' \\' '\n\n' < "$dep" | grep -E '/(nlohmann|coin|coin-or|simbody|pcl-[0-9.]+|CGAL|assimp|GL|boost|vtk-[0-9.]+)/|/(png|pngconf|zlib)\.h$' >&2; then
    echo "install test: $1 needs a private dependency (above)" >&2
    return 1
  fi
}
export -f check_header
export work include_dir
(cd "$include_dir" && find . -name '*.h' | sed 's|^\./||' | sort) > "$work/headers.txt"
xargs -P "$(nproc)" -I{} bash -c 'check_header "$@"' _ {} < "$work/headers.txt"
echo "install test: $(wc -l < "$work/headers.txt") installed headers compile alone with the standard library and Eigen"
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
