# libspine/core: errors, rotations, units and pi, seeded random numbers, the
# CSV reader, where share/ is, atomic files and all-or-nothing output folders,
# the program version. Depends on nothing else in libspine.
target_sources(libspine PRIVATE
  error.cc
  rotation.cc
  csv.cc
  share_directory.cc
  atomic_file.cc
  output_dir.cc
  version.cc
)
