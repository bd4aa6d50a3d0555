# The libspine library, split by domain; dependencies run one way. Simbody is
# private to simulation/ (its translation units include
# simulation/simbody_guard.h first); other third-party libraries stay behind
# the domain that needs them.
configure_file(libspine_paths.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/libspine_paths.h" @ONLY)

add_library(libspine version.cc)
# Each domain lists its own sources (one concept per file pair). Order
# follows the dependency direction:
#   core <- anatomy <- mesh <- model <- metrics <- simulation
#   <- optim (Ipopt) <- personalisation <- discovery, ik <- phantom
#   <- rendering <- io <- pipeline
foreach(domain core anatomy mesh model metrics simulation optim personalisation discovery ik registration phantom rendering io pipeline)
  add_subdirectory(${domain})
endforeach()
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
