# libspine/phantom: sources of the phantom domain.
target_sources(libspine PRIVATE
  example_patient.cc
)
