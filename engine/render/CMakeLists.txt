# render: OSMesa context, assimp meshes, cameras, PNG/MP4 output, PLplot figures.
# Only this module sees OSMesa, assimp, libpng and PLplot. GL entry points come from
# libOSMesa itself (it exports the whole GL 4.5 API); libGL/libEGL are never linked, so no
# loader can pick EGL or GLX over OSMesa.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(assimp REQUIRED CONFIG)
find_package(PNG REQUIRED)
file(GLOB render_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tvsim_render STATIC ${render_srcs})
target_include_directories(tvsim_render PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine/api)
target_compile_definitions(tvsim_render PRIVATE GL_GLEXT_PROTOTYPES)
target_link_libraries(tvsim_render
  PUBLIC tvsim_core nlohmann_json::nlohmann_json
  PRIVATE tvsim_warnings PkgConfig::OSMESA PkgConfig::PLPLOT assimp::assimp PNG::PNG Threads::Threads)
