# libspine/anatomy: sources of the anatomy domain.
target_sources(libspine PRIVATE
  level.cc
  curve_segment.cc
  patient.cc
  vertebral_frame.cc
  parametric_spine.cc
)
