# libspine/mesh: triangle meshes, mesh files, point-to-surface distances,
# similarity alignment and generated template vertebra/pelvis meshes.
#
# assimp reads mesh files (mesh_io.cc only). CGAL's AABB tree answers the
# closest-point queries (point_to_surface.cc only: the one translation unit
# that includes CGAL). Both stay private: no public header includes them.
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)

target_sources(libspine PRIVATE
  similarity_transform.cc
  triangle_mesh.cc
  mesh_io.cc
  point_to_surface.cc
  similarity_alignment.cc
  implicit_surface.cc
  vertebra_template.cc
  template_comparison.cc
)

# The AABB tree runs on CGAL::Simple_cartesian<double> (distances and closest
# points are constructions, computed in double anyway), so CGAL is used
# header-only: no GMP/MPFR, no -frounding-math, nothing to export.
# CGAL lives in /usr/include, a system directory: its warnings stay silent.
#
# assimp::assimp is an imported target: it is used in the build tree, and the
# installed package links the shared library by name (libassimp.so), so
# libspineConfig.cmake needs no find_dependency(assimp).
target_link_libraries(libspine PRIVATE
  $<BUILD_INTERFACE:assimp::assimp> $<INSTALL_INTERFACE:assimp>)
