# libspine/model: sources of the model domain.
target_sources(libspine PRIVATE
  stiffness_matrix.cc
  spine_model.cc
)
