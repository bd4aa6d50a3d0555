# libspine/optim: what libspine's Ipopt problems share (Ipopt's C++ TNLP API
# only; Simbody's libSimTKmath exports Ipopt's C API symbols, which we never
# call): the dense TNLP base, bounded least squares (personalisation and
# discovery) and the dense linear solver behind Ipopt's MA27 interface (IK).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_sources(libspine PRIVATE
  internal/bounded_levenberg_marquardt.cc
  internal/dense_tnlp.cc
  least_squares_nlp.cc
  internal/ipopt_dense_solver.cc
)
target_link_libraries(libspine PRIVATE PkgConfig::IPOPT)
