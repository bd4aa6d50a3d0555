# spine-avatar and spine-ik (included from tools/CMakeLists.txt), and the
# avatar builder, IK trial, avatar file and IK report sources of the library
# (kept here so the domain CMakeLists stay untouched). See docs/avatar.md.
target_sources(libspine PRIVATE
  ${PROJECT_SOURCE_DIR}/libspine/ik/avatar_builder.cc
  ${PROJECT_SOURCE_DIR}/libspine/ik/ik_trial.cc
  ${PROJECT_SOURCE_DIR}/libspine/io/avatar_file.cc
  ${PROJECT_SOURCE_DIR}/libspine/io/ik_report.cc)
foreach(tool spine-avatar spine-ik)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} ${CMAKE_CURRENT_LIST_DIR}/${source}.cc ${CMAKE_CURRENT_LIST_DIR}/tool_common.cc)
  target_link_libraries(${tool} PRIVATE libspine CLI11::CLI11 libspine_warnings)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
