# libspine/metrics: sources of the metrics domain.
target_sources(libspine PRIVATE
  curve_angles.cc
  isb_angles.cc
  vertebra_errors.cc
)
