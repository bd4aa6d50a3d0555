# Tests of the mesh domain (included from tests/CMakeLists.txt). Tests that
# read ../shared/data (real CT vertebrae) skip when it is absent.
add_executable(mesh_tests
  mesh_triangle_mesh_test.cc
  mesh_io_test.cc
  mesh_point_to_surface_test.cc
  mesh_similarity_alignment_test.cc
  mesh_implicit_surface_test.cc
  mesh_vertebra_template_test.cc
  mesh_template_comparison_test.cc
)
target_link_libraries(mesh_tests PRIVATE libspine_test_support nlohmann_json::nlohmann_json GTest::gtest_main
                                         libspine_warnings)
gtest_discover_tests(mesh_tests DISCOVERY_TIMEOUT 60)
