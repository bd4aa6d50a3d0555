# libspine/rendering: headless offscreen rendering (OSMesa, llvmpipe), PNG
# output (libpng), spine scenes and plots. OSMesa and libpng stay private to
# this domain: no OpenGL or libpng type appears in a public header.
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# 2D figures (plots, overlays, the summary page): Cairo with FreeType, text in
# DejaVu Sans (fonts-dejavu-core), loaded by file so no other font can stand in.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf freetype2)
# Cairo's headers for figure.cc alone (no other source sees them); the font
# paths are found in libspine/CMakeLists.txt (libspine_paths.h).
set_source_files_properties(figure.cc TARGET_DIRECTORY libspine PROPERTIES
  INCLUDE_DIRECTORIES "${CAIRO_INCLUDE_DIRS}")

target_sources(libspine PRIVATE
  image.cc
  figure.cc
  png_writer.cc
  png_reader.cc
  scene.cc
  mesh_primitives.cc
  camera.cc
  offscreen_renderer.cc
  spine_scene.cc
  plot.cc
  snapshots.cc
  patient_summary.cc
)
# libspine is a static library: its private link dependencies travel with the
# exported target. In the install interface, name the libraries by absolute
# path (what PkgConfig::OSMESA and PNG::PNG resolve to), so a
# find_package(libspine) consumer links them without defining those targets
# (cmake/libspineConfig.cmake.in does not look them up).
set(_rendering_install_libs "")
foreach(_lib IN LISTS OSMESA_LINK_LIBRARIES CAIRO_LINK_LIBRARIES PNG_LIBRARIES)
  list(APPEND _rendering_install_libs "$<INSTALL_INTERFACE:${_lib}>")
endforeach()
target_link_libraries(libspine PRIVATE
  $<BUILD_INTERFACE:PkgConfig::OSMESA>
  $<BUILD_INTERFACE:${CAIRO_LINK_LIBRARIES}>
  $<BUILD_INTERFACE:PNG::PNG>
  ${_rendering_install_libs})
