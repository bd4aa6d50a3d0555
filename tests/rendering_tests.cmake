# Tests of the rendering domain (included from tests/CMakeLists.txt).
add_executable(rendering_tests
  ${CMAKE_CURRENT_LIST_DIR}/render_image_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_bitmap_font_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_png_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_camera_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_offscreen_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_spine_scene_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_bend_result_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_tool_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/plot_charts_test.cc
)
target_link_libraries(rendering_tests PRIVATE libspine_test_support GTest::gtest_main libspine_warnings)
target_compile_definitions(rendering_tests PRIVATE
  LIBSPINE_SPINE_RENDER="$<TARGET_FILE:spine-render>")
add_dependencies(rendering_tests spine-render spine-bend)
gtest_discover_tests(rendering_tests DISCOVERY_TIMEOUT 60)
