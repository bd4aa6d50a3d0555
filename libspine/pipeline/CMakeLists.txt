# libspine/pipeline: the steps as library calls and the batch runner.
target_sources(libspine PRIVATE
  steps.cc
  manifest.cc
  content_hash.cc
  batch_runner.cc
)
