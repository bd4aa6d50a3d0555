# libspine/core: errors, rotations, units and pi, seeded random numbers, the
# CSV reader, bounded input files, SHA-256 and provenance, where share/ is,
# atomic files, all-or-nothing output folders and what they may replace,
# staging names, lock files, the program version, a small parallel loop.
# Depends on nothing else in libspine.
target_sources(libspine PRIVATE
  error.cc
  rotation.cc
  csv.cc
  line_reader.cc
  input_file.cc
  font_files.cc
  share_directory.cc
  atomic_file.cc
  staging.cc
  output_policy.cc
  output_dir.cc
  file_lock.cc
  version.cc
  sha256.cc
  provenance.cc
  signed_rank.cc
  binomial_tail.cc
  parallel_for.cc
)
find_package(Threads REQUIRED)
target_link_libraries(libspine PRIVATE Threads::Threads)
