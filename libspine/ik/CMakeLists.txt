# libspine/ik: the kinematic avatar of the 2023 paper (built from the
# patient, the scan and the registered markers; its skin rig) and
# regularised marker inverse kinematics over trials (Ipopt's C++ TNLP API
# only, through optim/).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_sources(libspine PRIVATE
  avatar_stiffness.cc
  avatar_model.cc
  avatar_marker_sets.cc
  skin_rig.cc
  avatar_builder.cc
  marker_ik_objective.cc
  ik_frame.cc
  warm_start.cc
  marker_matching.cc
  marker_map.cc
  trial_registration.cc
  marker_ik.cc
  window_ik_objective.cc
  window_smoother.cc
  internal/ik_ipopt.cc
  ik_trial.cc
  shape_fit.cc
)
target_link_libraries(libspine PRIVATE PkgConfig::IPOPT)
