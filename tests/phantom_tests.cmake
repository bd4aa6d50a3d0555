# Tests of the phantom's back surface, radio-opaque markers and marker
# trials; included from tests/CMakeLists.txt.
add_executable(phantom_tests
  phantom_skin_test.cc
  phantom_trial_test.cc
)
target_link_libraries(phantom_tests PRIVATE libspine_test_support GTest::gtest_main libspine_warnings)
gtest_discover_tests(phantom_tests DISCOVERY_TIMEOUT 60)
