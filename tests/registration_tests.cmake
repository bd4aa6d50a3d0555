# Tests of the registration domain (RANSAC marker registration, nearest-face
# marker transfer, the skin rig); included from tests/CMakeLists.txt. Test
# names carry the prefix "registration." (ctest -R registration).
add_executable(registration_tests
  registration_marker_registration_test.cc
  registration_marker_transfer_test.cc
  registration_skin_rig_test.cc
)
target_link_libraries(registration_tests PRIVATE libspine_test_support GTest::gtest_main libspine_warnings)
gtest_discover_tests(registration_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "registration.")
