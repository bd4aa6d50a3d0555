# libspine/ik: the kinematic avatar of the 2023 paper and regularised marker
# inverse kinematics (Ipopt's C++ TNLP API only), its Simbody Assembler peer,
# and the TRC marker-file reader (io/trc.cc, listed here).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_sources(libspine PRIVATE
  avatar_stiffness.cc
  avatar_model.cc
  avatar_marker_sets.cc
  synthetic_motion.cc
  marker_ik_objective.cc
  marker_ik.cc
  assembler_ik.cc
  shape_fit.cc
  ${PROJECT_SOURCE_DIR}/libspine/io/trc.cc
)
target_link_libraries(libspine PRIVATE PkgConfig::IPOPT)
