# The engine is one library (tvsim::engine) made of modules with one owner per dependency:
# only scene/ sees tinyxml2, only physics/ sees Bullet, only render/ sees OSMesa and assimp.

set(TVSIM_ROOT ${PROJECT_SOURCE_DIR})

function(tvsim_module name)
  cmake_parse_arguments(M "" "" "DIRS;PUBLIC;PRIVATE" ${ARGN})
  set(srcs)
  foreach(d IN LISTS M_DIRS)
    file(GLOB s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/*.cc)
    list(APPEND srcs ${s})
  endforeach()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${TVSIM_ROOT} ${TVSIM_ROOT}/engine/api)
  target_link_libraries(${name} PUBLIC ${M_PUBLIC} PRIVATE tvsim_warnings ${M_PRIVATE})
endfunction()

# core: math, errors, parameters, plain scene data (Eigen, fmt only)
tvsim_module(tvsim_core DIRS core api/tvsim scene/spec PUBLIC Eigen3::Eigen fmt::fmt)
# scene: XML -> SceneSpec
tvsim_module(tvsim_scene DIRS scene PUBLIC tvsim_core PRIVATE tinyxml2::tinyxml2)
# analytic: the papers' plants as ODEs
tvsim_module(tvsim_analytic DIRS analytic PUBLIC tvsim_core)
# physics: SceneSpec -> Bullet multibody world, integrators, effectors, actuators, sensors
tvsim_module(tvsim_physics DIRS physics physics/effectors PUBLIC tvsim_core tvsim_analytic PRIVATE tvsim::bullet)
# io: logs, summary, manifest, plots
tvsim_module(tvsim_io DIRS io PUBLIC tvsim_core nlohmann_json::nlohmann_json Threads::Threads)
# sim: the run loop, the step-callback bus, plugin loading
tvsim_module(tvsim_sim DIRS sim PUBLIC tvsim_core tvsim_io tvsim_physics tvsim_analytic tvsim_render ${CMAKE_DL_LIBS})
# campaign: sweep files, worker processes, results tables, Slurm job arrays
tvsim_module(tvsim_campaign DIRS campaign PUBLIC tvsim_core tvsim_scene tvsim_sim nlohmann_json::nlohmann_json PRIVATE tinyxml2::tinyxml2)

add_subdirectory(render)

add_library(tvsim_engine INTERFACE)
target_link_libraries(tvsim_engine INTERFACE tvsim_campaign tvsim_scene tvsim_sim tvsim_render tvsim_io tvsim_physics tvsim_analytic tvsim_core)
add_library(tvsim::engine ALIAS tvsim_engine)

target_compile_definitions(tvsim_sim PRIVATE TVSIM_VERSION="${PROJECT_VERSION}" TVSIM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
