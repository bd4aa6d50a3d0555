# Tests of accuracy scoring (included from tests/CMakeLists.txt): ISB
# angles, vertebra errors and spine-score end to end.
add_executable(score_tests
  score_isb_angles_test.cc
  score_vertebra_errors_test.cc
  score_tool_test.cc
)
target_link_libraries(score_tests PRIVATE libspine_test_support nlohmann_json::nlohmann_json GTest::gtest_main
                                          libspine_warnings)
target_compile_definitions(score_tests PRIVATE LIBSPINE_SPINE_SCORE="$<TARGET_FILE:spine-score>")
add_dependencies(score_tests spine-score)
gtest_discover_tests(score_tests DISCOVERY_TIMEOUT 60)
