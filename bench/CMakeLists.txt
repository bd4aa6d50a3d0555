# Benchmarks (never run as timed tests; each reports a ratio against a peer
# or yardstick run in the same process, see the docs of each domain).
foreach(bench bench_bending bench_personalise bench_discovery bench_identifiability bench_render
              bench_figures
              bench_c3d bench_stiffness_uncertainty bench_cohort_fit bench_cohort_search)
  add_executable(${bench} ${bench}.cc)
  target_link_libraries(${bench} PRIVATE libspine libspine_warnings)
endforeach()
# The Ipopt IK against its Simbody Assembler peer on a phantom trial.
add_executable(bench_ik bench_ik.cc)
target_link_libraries(bench_ik PRIVATE libspine_testing libspine_warnings)
# spine-ik's peak memory and frames/s against the trial's length, streamed
# and whole-trial (docs/ik.md, "Long trials").
add_executable(bench_ik_stream bench_ik_stream.cc)
target_link_libraries(bench_ik_stream PRIVATE libspine_testing libspine_warnings)
# What the output-safety checks add to spine-bend, against the bend
# (docs/reliability.md, "Cost of the output-safety checks").
add_executable(bench_output_checks bench_output_checks.cc)
target_link_libraries(bench_output_checks PRIVATE libspine nlohmann_json::nlohmann_json
                                                  libspine_warnings)

if(LIBSPINE_BUILD_TESTS)
  # Smoke run only (30 frames: it runs and prints its table; never timed).
  # The 6000-frame run is `bench_ik` without arguments (docs/ik.md).
  add_test(NAME bench_ik_smoke COMMAND bench_ik --frames 30 --peer-accuracy 1e-3)
  add_test(NAME bench_ik_stream_smoke COMMAND bench_ik_stream --frames 50)
  add_test(NAME bench_output_checks_smoke COMMAND bench_output_checks --runs 1)
  # The C3D generator of bench_trial.sh writes (never timed here).
  add_test(NAME bench_c3d_smoke COMMAND bench_c3d ${CMAKE_CURRENT_BINARY_DIR}/bench_c3d_smoke.c3d
                                        4 50 100 dec integer)
endif()
