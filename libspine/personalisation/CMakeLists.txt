# libspine/personalisation: stiffness personalisation with Ipopt (C++ TNLP
# API only; Simbody's libSimTKmath exports Ipopt's C API symbols, which we
# never call).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_sources(libspine PRIVATE
  flexibility.cc
  least_squares_nlp.cc
  bending_sensitivity.cc
  personalisation.cc
  sensitivity_study.cc
)
target_link_libraries(libspine PRIVATE PkgConfig::IPOPT)
