# Rendering tools (included from tools/CMakeLists.txt) and the rendering
# benchmark (kept here so bench/CMakeLists.txt stays untouched).
add_executable(spine-render ${CMAKE_CURRENT_LIST_DIR}/spine_render.cc ${CMAKE_CURRENT_LIST_DIR}/tool_common.cc)
target_link_libraries(spine-render PRIVATE libspine CLI11::CLI11 libspine_warnings)
install(TARGETS spine-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(LIBSPINE_BUILD_BENCH)
  add_executable(bench_render ${PROJECT_SOURCE_DIR}/bench/bench_render.cc)
  target_link_libraries(bench_render PRIVATE libspine libspine_warnings)
  # Beside bench_bending in the build tree.
  set_target_properties(bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
