# Tests of the avatar tools (included from tests/CMakeLists.txt): the avatar
# file, spine-avatar and spine-ik end to end on share/examples/phantom01.
add_executable(avatar_tests
  avatar_file_test.cc
  avatar_tools_test.cc
)
target_link_libraries(avatar_tests PRIVATE libspine_test_support nlohmann_json::nlohmann_json GTest::gtest_main
                                           libspine_warnings)
target_compile_definitions(avatar_tests PRIVATE LIBSPINE_SPINE_AVATAR="$<TARGET_FILE:spine-avatar>"
                                                LIBSPINE_SPINE_IK="$<TARGET_FILE:spine-ik>")
add_dependencies(avatar_tests spine-avatar spine-ik)
gtest_discover_tests(avatar_tests DISCOVERY_TIMEOUT 60)
