# Tests of the ik domain (the kinematic avatar, marker IK and its Simbody
# Assembler peer), of the optim domain (Ipopt) and of the TRC reader;
# included from tests/CMakeLists.txt. trc_test reads
# ../shared/data/opensim-trc and skips when it is absent.
add_executable(ik_tests
  ik_avatar_stiffness_test.cc
  ik_avatar_model_test.cc
  ik_marker_ik_test.cc
  optim_ipopt_dense_solver_test.cc
  optim_least_squares_test.cc
  ik_assembler_peer_test.cc
  trc_test.cc
)
target_link_libraries(ik_tests PRIVATE libspine_test_support GTest::gtest_main libspine_warnings)
gtest_discover_tests(ik_tests DISCOVERY_TIMEOUT 60)

# Benchmark of the Ipopt IK against the Assembler peer on a phantom trial
# (bench/ has no IK fragment of its own). ctest only runs it on 30 frames as
# a smoke test (it runs and prints its table; never timed); the issue's
# 6000-frame run is `bench_ik` without arguments (docs/ik.md).
if(LIBSPINE_BUILD_BENCH)
  add_executable(bench_ik ${PROJECT_SOURCE_DIR}/bench/bench_ik.cc)
  target_link_libraries(bench_ik PRIVATE libspine libspine_warnings)
  add_test(NAME bench_ik_smoke COMMAND bench_ik --frames 30 --peer-accuracy 1e-3)
endif()
