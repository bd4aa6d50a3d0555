# libspine/registration: rigid registration of corresponding marker sets
# (RANSAC) and nearest-face transfer of markers onto a skin mesh. See
# docs/registration.md.
#
# PCL (RANSAC: sample_consensus; kd-tree: kdtree) is private to the .cc files
# of this folder: no public header includes it. Its headers are included as
# SYSTEM, so their warnings stay silent.
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search sample_consensus)

target_sources(libspine PRIVATE
  marker_registration.cc
  marker_transfer.cc
)
target_include_directories(libspine SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(libspine PRIVATE ${PCL_DEFINITIONS})
# In the build tree the imported PCL targets (with their dependencies); the
# installed package links the shared libraries by name (libpcl_*.so, the
# libspine .cc files use only precompiled PCL instantiations), so
# libspineConfig.cmake needs no find_dependency(PCL).
target_link_libraries(libspine PRIVATE
  "$<BUILD_INTERFACE:${PCL_LIBRARIES}>"
  $<INSTALL_INTERFACE:pcl_sample_consensus>
  $<INSTALL_INTERFACE:pcl_search>
  $<INSTALL_INTERFACE:pcl_kdtree>
  $<INSTALL_INTERFACE:pcl_common>)
