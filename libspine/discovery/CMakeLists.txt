# libspine/discovery: candidate model extensions and the held-out search.
target_sources(libspine PRIVATE
  effect_library.cc
  effects.cc
  variant_model.cc
  discover.cc
)
