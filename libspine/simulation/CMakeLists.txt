# libspine/simulation: sources of the simulation domain.
target_sources(libspine PRIVATE
  lateral_bending.cc
  bend_patient.cc
)
