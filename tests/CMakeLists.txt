find_package(GTest REQUIRED)
include(GoogleTest)

add_library(libspine_test_support STATIC test_support.cc)
target_link_libraries(libspine_test_support PUBLIC libspine GTest::gtest)
target_compile_definitions(libspine_test_support PUBLIC
  LIBSPINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LIBSPINE_SPINE_BEND="$<TARGET_FILE:spine-bend>"
  LIBSPINE_SPINE_BATCH="$<TARGET_FILE:spine-batch>"
  LIBSPINE_SPINE_PHANTOM="$<TARGET_FILE:spine-phantom>")

# One executable for the library's unit tests (one test file per concept),
# one for the Simbody translation-unit trap, one for the tools.
add_executable(libspine_tests
  rotation_test.cc
  vertebral_frame_test.cc
  stiffness_matrix_test.cc
  tables_test.cc
  curve_angles_test.cc
  patient_json_test.cc
  lateral_bending_test.cc
  output_dir_test.cc
  personalisation_test.cc
  discovery_test.cc
  phantom_patient_test.cc
  shape_fit_test.cc
  avatar_skin_check_test.cc
  avatar_correction_test.cc
)
target_link_libraries(libspine_tests PRIVATE libspine_test_support nlohmann_json::nlohmann_json GTest::gtest_main libspine_warnings)
gtest_discover_tests(libspine_tests DISCOVERY_TIMEOUT 60)

# Compiled with the project's flags; would crash in realizeTopology() if
# NDEBUG crept into a Simbody translation unit.
add_executable(ndebug_trap_test ndebug_trap_test.cc)
target_link_libraries(ndebug_trap_test PRIVATE ${Simbody_LIBRARIES} GTest::gtest_main libspine_warnings)
target_include_directories(ndebug_trap_test SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_include_directories(ndebug_trap_test PRIVATE ${PROJECT_SOURCE_DIR}/libspine)
gtest_discover_tests(ndebug_trap_test DISCOVERY_TIMEOUT 60)

add_executable(tools_test tools_test.cc batch_test.cc)
target_link_libraries(tools_test PRIVATE libspine_test_support nlohmann_json::nlohmann_json GTest::gtest_main libspine_warnings)
add_dependencies(tools_test spine-bend spine-batch spine-phantom)
gtest_discover_tests(tools_test DISCOVERY_TIMEOUT 60)

# Validation against the papers' published numbers (ctest -L validation).
add_executable(validation_tests validation_personalisation_test.cc validation_ik_test.cc)
target_link_libraries(validation_tests PRIVATE libspine_test_support GTest::gtest_main libspine_warnings)
target_compile_definitions(validation_tests PRIVATE LIBSPINE_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(validation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# cmake --install, then find_package(libspine) from another project.
add_test(NAME install_and_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_find_package PROPERTIES LABELS install TIMEOUT 600)

# spine-batch on a real single-node Slurm (installs slurm-wlm and munge,
# rewrites /etc/slurm): runs under CI=true or LIBSPINE_SLURM_TEST=1, else
# reports itself skipped.
add_test(NAME slurm_array_job
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/slurm_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(slurm_array_job PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 900)

# Domain test suites kept in their own fragments.
include(${CMAKE_CURRENT_SOURCE_DIR}/mesh_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/rendering_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/ik_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/registration_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/phantom_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/score_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/avatar_tests.cmake OPTIONAL)
