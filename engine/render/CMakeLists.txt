# render: OSMesa context, assimp meshes, cameras, PNG/MP4 output.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(assimp REQUIRED CONFIG)
find_package(PNG REQUIRED)
file(GLOB render_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tvsim_render STATIC ${render_srcs})
target_include_directories(tvsim_render PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine/api)
target_link_libraries(tvsim_render PUBLIC tvsim_core PRIVATE tvsim_warnings PkgConfig::OSMESA assimp::assimp PNG::PNG Threads::Threads)
