# libspine/personalisation: stiffness personalisation (Ipopt through
# optim/least_squares_nlp.h; no Ipopt header here).
target_sources(libspine PRIVATE
  flexibility.cc
  bending_sensitivity.cc
  personalisation.cc
  sensitivity_study.cc
)
