# render: OSMesa context, assimp meshes, cameras, PNG/MP4 output, PLplot figures, text.
# Only this module sees OSMesa, assimp, libpng, PLplot, FreeType and fontconfig. GL entry points come from
# libOSMesa itself (it exports the whole GL 4.5 API); libGL/libEGL are never linked, so no
# loader can pick EGL or GLX over OSMesa.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(assimp REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
tvsim_module(render
  PUBLIC tvsim_io tvsim_spec
  PRIVATE PkgConfig::OSMESA PkgConfig::PLPLOT assimp::assimp PNG::PNG Freetype::Freetype PkgConfig::FONTCONFIG Threads::Threads fmt::fmt)
target_compile_definitions(tvsim_render PRIVATE GL_GLEXT_PROTOTYPES)
