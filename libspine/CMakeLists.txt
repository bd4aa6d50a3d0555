# The libspine library, split by domain; dependencies run one way. Simbody is
# private to simulation/ (its translation units include
# simulation/internal/simbody_guard.h first); other third-party libraries
# stay behind the domain that needs them, in headers under internal/ that are
# not installed.
# The figures' typeface (rendering/figure), loaded by file so that no other
# font can stand in for it.
find_file(LIBSPINE_DEJAVU_SANS DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu NO_DEFAULT_PATH)
find_file(LIBSPINE_DEJAVU_SANS_BOLD DejaVuSans-Bold.ttf PATHS /usr/share/fonts/truetype/dejavu
          NO_DEFAULT_PATH)
if(NOT LIBSPINE_DEJAVU_SANS OR NOT LIBSPINE_DEJAVU_SANS_BOLD)
  message(FATAL_ERROR "DejaVu Sans not found in /usr/share/fonts/truetype/dejavu: "
                      "install fonts-dejavu-core (scripts/setup.sh)")
endif()
configure_file(libspine_paths.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/libspine_paths.h" @ONLY)

add_library(libspine)
# The layers of libspine, lowest first: a folder includes only folders
# before it in this list (docs/architecture.md; tests/libspine_layering_test.cc
# reads this list and fails on an include that climbs it). Each folder lists
# its own sources in its own CMakeLists.txt.
set(LIBSPINE_LAYERS core anatomy mesh model metrics simulation optim personalisation discovery
    registration ik phantom rendering io pipeline
    CACHE INTERNAL "libspine's folders, lowest layer first")
foreach(layer IN LISTS LIBSPINE_LAYERS)
  add_subdirectory(${layer})
endforeach()
# What the build is made from, for the provenance of every result
# (core/provenance.h): the dependencies' versions as their folders found
# them, and the commit when built from a git checkout.
get_directory_property(LIBSPINE_IPOPT_VERSION DIRECTORY optim DEFINITION IPOPT_VERSION)
get_directory_property(LIBSPINE_PCL_VERSION DIRECTORY registration DEFINITION PCL_VERSION)
get_directory_property(LIBSPINE_CGAL_VERSION DIRECTORY mesh DEFINITION CGAL_VERSION)
get_directory_property(LIBSPINE_ASSIMP_VERSION DIRECTORY mesh DEFINITION assimp_VERSION)
get_directory_property(LIBSPINE_OSMESA_VERSION DIRECTORY rendering DEFINITION OSMESA_VERSION)
set(LIBSPINE_SIMBODY_VERSION "${Simbody_VERSION}")
set(LIBSPINE_GIT_COMMIT "")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                  OUTPUT_VARIABLE LIBSPINE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
endif()
configure_file(libspine_build_info.h.in
               "${CMAKE_CURRENT_BINARY_DIR}/generated/libspine_build_info.h" @ONLY)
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
# Public headers only: internal/ folders (Ipopt, nlohmann, Simbody) and the
# test-only testing/ folder stay in the source tree.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/libspine
        FILES_MATCHING PATTERN "*.h"
        PATTERN "internal" EXCLUDE
        PATTERN "testing" EXCLUDE)

# Test-only code: the Simbody Assembler peer of the marker IK and synthetic
# avatar motion, linked by tests and benches, never installed.
if(LIBSPINE_BUILD_TESTS OR LIBSPINE_BUILD_BENCH)
  add_subdirectory(testing)
endif()
