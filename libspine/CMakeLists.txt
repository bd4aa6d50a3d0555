# The libspine library, split by domain. Dependencies run one way:
#   core <- anatomy <- model <- metrics <- simulation <- io
# Simbody is private to simulation/ (its translation units include
# simulation/simbody_guard.h first).
configure_file(libspine_paths.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/libspine_paths.h" @ONLY)

add_library(libspine
  version.cc
  core/error.cc
  core/rotation.cc
  anatomy/level.cc
  anatomy/curve_segment.cc
  anatomy/patient.cc
  anatomy/vertebral_frame.cc
  anatomy/parametric_spine.cc
  model/stiffness_matrix.cc
  model/spine_model.cc
  metrics/curve_angles.cc
  simulation/lateral_bending.cc
  simulation/bend_patient.cc
  io/csv.cc
  io/tables.cc
  io/patient_json.cc
  io/bending_report_json.cc
  io/output_dir.cc
  phantom/example_patient.cc
)
add_library(libspine::libspine ALIAS libspine)
set_target_properties(libspine PROPERTIES OUTPUT_NAME spine EXPORT_NAME libspine)
target_include_directories(libspine
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/libspine>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(libspine
  PUBLIC Eigen3::Eigen
  PRIVATE ${Simbody_LIBRARIES} nlohmann_json::nlohmann_json fmt::fmt
          $<BUILD_INTERFACE:libspine_warnings>)
target_include_directories(libspine SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})

install(TARGETS libspine EXPORT libspineTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/libspine
        FILES_MATCHING PATTERN "*.h")
