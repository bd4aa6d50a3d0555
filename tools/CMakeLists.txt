# Thin command-line tools: parse flags, call the library, write outputs.
foreach(tool spine-bend spine-personalize spine-phantom spine-batch spine-discover)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} ${source}.cc tool_common.cc)
  target_link_libraries(${tool} PRIVATE libspine CLI11::CLI11 libspine_warnings)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/rendering_tools.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/score_tools.cmake OPTIONAL)
