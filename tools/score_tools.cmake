# spine-score (included from tools/CMakeLists.txt) and the score report
# sources of the library (kept here so libspine/io/CMakeLists.txt stays untouched).
target_sources(libspine PRIVATE ${PROJECT_SOURCE_DIR}/libspine/io/score_report.cc)
add_executable(spine-score ${CMAKE_CURRENT_LIST_DIR}/spine_score.cc ${CMAKE_CURRENT_LIST_DIR}/tool_common.cc)
target_link_libraries(spine-score PRIVATE libspine CLI11::CLI11 libspine_warnings)
install(TARGETS spine-score RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
