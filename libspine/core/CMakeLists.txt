# libspine/core: sources of the core domain.
target_sources(libspine PRIVATE
  error.cc
  rotation.cc
)
