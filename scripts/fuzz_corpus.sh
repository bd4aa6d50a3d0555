#!/usr/bin/env bash
# Fills the libFuzzer corpora: DEST/HARNESS/ for every harness of fuzz/,
# from the hand-made seeds (fuzz/seeds/), the examples (share/examples/,
# share/templates/) and the third-party data of ../shared/data (real CT
# meshes, an OpenSim TRC, C3D files; see its README). Large meshes are cut
# to a few hundred faces and C3D files to 3 frames (the real bytes of their
# start, a consistent header), so that each execution stays short.
# Nothing here is committed.
# Usage: scripts/fuzz_corpus.sh DEST
set -euo pipefail
dest=${1:?usage: fuzz_corpus.sh DEST}
root=$(cd "$(dirname "$0")/.." && pwd)
shared=${LIBSPINE_SHARED_DATA:-$root/../shared/data}
seeds=$root/fuzz/seeds
examples=$root/share/examples

# Facets kept from a binary STL, and vertices kept from an ASCII PLY.
small_facets=16
large_facets=200
ply_vertices=60

# put HARNESS FILE [NAME]: copies FILE into the corpus of HARNESS.
put() {
  mkdir -p "$dest/$1"
  cp "$2" "$dest/$1/${3:-$(basename "$2")}"
}

# The first N facets of the binary STL $1, with the facet count patched, to $2.
slice_stl() {
  local n=$3
  {
    head -c 80 "$1"
    printf "$(printf '\\x%02x\\x%02x\\x%02x\\x%02x' $((n & 255)) $((n >> 8 & 255)) \
      $((n >> 16 & 255)) $((n >> 24 & 255)))"
    head -c $((84 + 50 * n)) "$1" | tail -c +85
  } > "$2"
}

# The first N vertices of the ASCII PLY $1 and the faces among them, as PLY
# to $2 and as OBJ to $3.
slice_ply() {
  awk -v keep="$4" -v ply="$2" -v obj="$3" '
    BEGIN { in_header = 1; v = 0; nf = 0 }
    in_header {
      if ($1 == "element" && $2 == "vertex") { nv = $3 }
      else if ($1 == "end_header") { in_header = 0 }
      else if ($1 == "ply" || $1 == "format" || $1 == "comment") { header = header $0 "\n" }
      next
    }
    v < nv { if (v < keep) vertex[v] = $1 " " $2 " " $3; v++; next }
    {
      ok = 1
      for (k = 2; k <= $1 + 1; k++) if ($k >= keep) ok = 0
      if (ok) face[nf++] = $0
    }
    END {
      printf "%s", header > ply
      printf "element vertex %d\n", keep > ply
      printf "property double x\nproperty double y\nproperty double z\n" > ply
      printf "element face %d\nproperty list uchar int vertex_indices\nend_header\n", nf > ply
      print "# cut from a libspine example" > obj
      for (i = 0; i < keep; i++) { print vertex[i] > ply; print "v " vertex[i] > obj }
      for (i = 0; i < nf; i++) {
        print face[i] > ply
        n = split(face[i], f, " ")
        line = "f"
        for (k = 2; k <= n; k++) line = line " " (f[k] + 1)
        print line > obj
      }
    }' "$1"
}

# The header and first N frames of the Intel C3D $1 (analog samples
# included), its header's last frame set to match, to $2: the reader takes
# the frame count the file's size bears out (docs/formats.md).
cut_c3d() {
  local n=$3 word
  word() { od -An -tu2 -j $((2 * ($1 - 1))) -N2 "$2" | tr -d ' '; }
  local points analog first start float
  points=$(word 2 "$1")
  analog=$(word 3 "$1")
  first=$(word 4 "$1")
  start=$(word 9 "$1")
  # The sign bit of the header's scale (words 7-8): floats if set.
  float=$(( $(od -An -tu1 -j 15 -N1 "$1" | tr -d ' ') >= 128 ))
  local frame_bytes=$(((4 * points + analog) * (float ? 4 : 2)))
  head -c $(((start - 1) * 512 + n * frame_bytes)) "$1" > "$2"
  local last=$((first + n - 1))
  printf "$(printf '\\x%02x\\x%02x' $((last & 255)) $((last >> 8 & 255)))" |
    dd of="$2" bs=1 seek=8 conv=notrunc status=none
}

for dir in "$seeds"/*/; do
  harness=$(basename "$dir")
  for f in "$dir"*; do [ -f "$f" ] && put "$harness" "$f"; done
done
# The bending harnesses are named after their file; the seeds folders after
# what they hold.
for h in bending_reconstruction bending_markers; do mkdir -p "$dest/$h"; done

for f in "$examples"/*/patient.json "$examples"/*/truth/exact_patient.json; do
  put patient_json "$f" "$(basename "$(dirname "$f")")_$(basename "$f")"
done
for f in "$examples"/*/bending/*_reconstruction.csv; do
  put bending_reconstruction "$f" && put csv "$f"
done
for f in "$examples"/*/bending/*_xray_markers.csv; do
  put bending_markers "$f" && put csv "$f"
done
for f in "$examples"/*/scan/markers.json; do put scan_markers "$f"; done
for f in "$examples"/*/truth/truth.json; do put score_poses "$f"; done
for f in "$examples"/*/trials/*.trc; do put trc "$f"; done
for f in "$root"/share/stiffness/*.csv "$root"/share/anatomy/*.csv "$root"/share/avatar/*.csv; do
  put csv "$f"
done
mkdir -p "$dest/mesh_stl" "$dest/mesh_ply" "$dest/mesh_obj"
for f in "$root"/share/templates/*.stl; do
  name=$(basename "$f" .stl)
  slice_stl "$f" "$dest/mesh_stl/template_${name}_${small_facets}.stl" "$small_facets"
  slice_stl "$f" "$dest/mesh_stl/template_${name}_${large_facets}.stl" "$large_facets"
done
for f in "$examples"/*/scan/*.ply "$examples"/*/truth/*.ply; do
  name=$(basename "$f" .ply)
  slice_ply "$f" "$dest/mesh_ply/$name.ply" "$dest/mesh_obj/$name.obj" "$ply_vertices"
done

if [ -d "$shared" ]; then
  for f in "$shared"/verse004/*.stl; do
    name=$(basename "$f" .stl)
    slice_stl "$f" "$dest/mesh_stl/${name}_${small_facets}.stl" "$small_facets"
    slice_stl "$f" "$dest/mesh_stl/${name}_${large_facets}.stl" "$large_facets"
  done
  for f in "$shared"/opensim-trc/*.trc; do put trc "$f"; done
  mkdir -p "$dest/c3d"
  for f in "$shared"/c3d/*.c3d; do
    cut_c3d "$f" "$dest/c3d/$(basename "$f" .c3d)_3frames.c3d" 3
  done
else
  echo "fuzz_corpus: $shared absent: corpora without the third-party data" >&2
fi
for d in "$dest"/*/; do
  echo "fuzz_corpus: $(basename "$d"): $(find "$d" -type f | wc -l) files"
done
