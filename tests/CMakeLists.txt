find_package(GTest REQUIRED)
include(GoogleTest)

# Fixtures shared by the suites (example patients, phantoms, tool runs).
add_library(libspine_test_support STATIC test_support.cc)
target_link_libraries(libspine_test_support PUBLIC libspine_testing GTest::gtest
                                                   nlohmann_json::nlohmann_json)
set(_tool_paths "")
foreach(tool IN LISTS LIBSPINE_TOOLS)
  string(TOUPPER "${tool}" _name)
  string(REPLACE "-" "_" _name "${_name}")
  list(APPEND _tool_paths "LIBSPINE_${_name}=\"$<TARGET_FILE:${tool}>\"")
endforeach()
target_compile_definitions(libspine_test_support PUBLIC
  LIBSPINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LIBSPINE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  ${_tool_paths})

# One executable per folder it tests, FOLDER_tests, built from the files
# FOLDER_*_test.cc (or FOLDER_test.cc): the name says what a failure is about.
function(libspine_test_suite folder)
  foreach(source IN LISTS ARGN)
    if(NOT source MATCHES "^${folder}(_[a-z0-9_]+)?_test\\.cc$")
      message(FATAL_ERROR "tests/${source}: a test of ${folder}/ is named ${folder}_..._test.cc")
    endif()
  endforeach()
  add_executable(${folder}_tests ${ARGN})
  target_link_libraries(${folder}_tests PRIVATE libspine_test_support GTest::gtest_main
                                                libspine_warnings)
  gtest_discover_tests(${folder}_tests DISCOVERY_TIMEOUT 60 ${LIBSPINE_SUITE_PROPERTIES})
endfunction()

libspine_test_suite(core core_rotation_test.cc core_output_dir_test.cc core_csv_test.cc
  core_input_file_test.cc core_sha256_test.cc core_signed_rank_test.cc core_parallel_for_test.cc
  core_binomial_tail_test.cc)
libspine_test_suite(anatomy anatomy_vertebral_frame_test.cc anatomy_marker_trial_stream_test.cc)
libspine_test_suite(mesh
  mesh_triangle_mesh_test.cc
  mesh_io_test.cc
  mesh_point_to_surface_test.cc
  mesh_similarity_alignment_test.cc
  mesh_implicit_surface_test.cc
  mesh_vertebra_template_test.cc
  mesh_template_comparison_test.cc)
libspine_test_suite(model model_stiffness_matrix_test.cc)
libspine_test_suite(metrics
  metrics_curve_angles_test.cc
  metrics_isb_angles_test.cc
  metrics_vertebra_errors_test.cc)
libspine_test_suite(simulation simulation_lateral_bending_test.cc)
libspine_test_suite(optim optim_ipopt_dense_solver_test.cc optim_least_squares_test.cc)
libspine_test_suite(personalisation personalisation_test.cc)
libspine_test_suite(discovery discovery_test.cc discovery_all_observables_fit_test.cc
                    discovery_cohort_fit_test.cc discovery_patient_pooling_test.cc
                    discovery_cohort_discover_test.cc)
libspine_test_suite(registration
  registration_marker_registration_test.cc
  registration_marker_transfer_test.cc)
libspine_test_suite(ik
  ik_avatar_stiffness_test.cc
  ik_avatar_model_test.cc
  ik_skin_rig_test.cc
  ik_marker_ik_test.cc
  ik_warm_start_test.cc
  ik_window_smoother_test.cc
  ik_marker_matching_test.cc
  ik_shape_fit_test.cc
  ik_avatar_skin_check_test.cc
  ik_avatar_correction_test.cc
  ik_trial_stream_test.cc
  ik_trial_registration_test.cc)
libspine_test_suite(testing testing_assembler_ik_test.cc)
libspine_test_suite(phantom phantom_patient_test.cc phantom_skin_test.cc phantom_trial_test.cc)
libspine_test_suite(rendering
  rendering_image_test.cc
  rendering_figure_test.cc
  rendering_png_test.cc
  rendering_camera_test.cc
  rendering_offscreen_test.cc
  rendering_spine_scene_test.cc
  rendering_bend_result_test.cc
  rendering_plot_test.cc
  rendering_patient_summary_test.cc)
libspine_test_suite(io
  io_tables_test.cc
  io_patient_json_test.cc
  io_trc_test.cc
  io_ik_report_test.cc
  io_c3d_test.cc
  io_trial_test.cc
  io_trial_frame_files_test.cc
  io_avatar_file_test.cc
  io_json_reader_test.cc
  io_fuzz_regressions_test.cc)
# The tools end to end (they run the built executables).
libspine_test_suite(tools
  tools_test.cc
  tools_batch_test.cc
  tools_render_test.cc
  tools_score_test.cc
  tools_avatar_test.cc
  tools_output_test.cc
  tools_model_test.cc
  tools_trial_test.cc
  tools_cohort_test.cc)
add_dependencies(tools_tests ${LIBSPINE_TOOLS})
# Validation against the papers' published numbers (ctest -L validation).
set(LIBSPINE_SUITE_PROPERTIES PROPERTIES LABELS validation)
libspine_test_suite(validation validation_personalisation_test.cc validation_ik_test.cc)
unset(LIBSPINE_SUITE_PROPERTIES)

# The folder graph: no include climbs the order of LIBSPINE_LAYERS, every
# library source is listed by its own folder (docs/architecture.md).
add_executable(libspine_layering_tests libspine_layering_test.cc)
target_link_libraries(libspine_layering_tests PRIVATE GTest::gtest_main libspine_warnings)
string(REPLACE ";" "," _layers "${LIBSPINE_LAYERS}")
target_compile_definitions(libspine_layering_tests PRIVATE
  LIBSPINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LIBSPINE_LAYERS="${_layers}")
gtest_discover_tests(libspine_layering_tests DISCOVERY_TIMEOUT 60)

# Compiled with the project's flags; would crash in realizeTopology() if
# NDEBUG crept into a Simbody translation unit.
add_executable(simulation_ndebug_trap_test simulation_ndebug_trap_test.cc)
target_link_libraries(simulation_ndebug_trap_test PRIVATE ${Simbody_LIBRARIES} GTest::gtest_main
                                                          libspine_warnings)
target_include_directories(simulation_ndebug_trap_test SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_include_directories(simulation_ndebug_trap_test PRIVATE ${PROJECT_SOURCE_DIR}/libspine)
gtest_discover_tests(simulation_ndebug_trap_test DISCOVERY_TIMEOUT 60)

# cmake --install, then find_package(libspine) from another project that
# compiles every installed header on its own.
add_test(NAME install_and_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_find_package PROPERTIES LABELS install TIMEOUT 900)

# spine-batch on a real single-node Slurm (installs slurm-wlm and munge,
# rewrites /etc/slurm): runs under CI=true or LIBSPINE_SLURM_TEST=1, else
# reports itself skipped.
add_test(NAME slurm_array_job
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/slurm_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(slurm_array_job PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 900)
