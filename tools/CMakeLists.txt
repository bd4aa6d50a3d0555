# Thin command-line tools: parse flags, call one pipeline step, exit code.
# tool_common (exit codes, error reporting) is compiled once for all of them.
add_library(libspine_tool_common STATIC tool_common.cc)
target_link_libraries(libspine_tool_common PUBLIC libspine CLI11::CLI11 PRIVATE libspine_warnings)

set(LIBSPINE_TOOLS spine-bend spine-personalize spine-phantom spine-batch spine-discover
    spine-avatar spine-ik spine-render spine-score spine-trial)
foreach(tool IN LISTS LIBSPINE_TOOLS)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} ${source}.cc)
  target_link_libraries(${tool} PRIVATE libspine_tool_common libspine_warnings)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
set(LIBSPINE_TOOLS ${LIBSPINE_TOOLS} PARENT_SCOPE)
