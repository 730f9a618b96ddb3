# The engine: one static library per module, each the only owner of its dependencies.
#
# Layers (a module may include and link only the modules below it; docs/architecture.md):
#   api       the plugin API, self-contained: Eigen and the standard library only (installed)
#   core      interfaces every engine module shares: World, LinkPose, seeded RNG, shared laws
#   spec      SceneSpec, plain data
#   xml       the XML reader core: documents, attributes and typed values with file:line (tinyxml2)
#   scene     XML -> SceneSpec
#   import    URDF (urdfdom) and MJCF (MuJoCo, optional) -> MultibodySpec
#   analytic  the papers' plants as ODEs
#   physics   SceneSpec -> Bullet multibody world (Bullet)
#   io        channels, CSV and HDF5 logs, JSON files, the frame-sink interface (nlohmann-json, HDF5)
#   render    OSMesa frames, assimp meshes, PNG, PLplot figures
#   sim       the run loop and the step bus (links physics and analytic privately; never render)
#   campaign  sweeps and worker processes
#   testing   the plugin test kit (tvsim/testing.h: scenes in memory, histories, comparisons)
#   app       the tvsim command
#
# Every module library (and controllers and app) is also compiled into the one shared
# library libtvsim.so (cmake/tvsim_install.cmake) that the tvsim executable, the test kit
# and plugins link.
#
# Each module's headers are reachable only through its own include tree,
# ${TVSIM_INCLUDE_TREES}/<module>/engine/<module> (a symbolic link to the source folder),
# which the module exports to what links it. An `#include "engine/physics/..."` in a module
# that does not link tvsim_physics therefore fails to compile. scripts/check_layering.py
# (a ctest test) checks the same rules over the include graph, including third-party
# headers that the compiler's default paths would otherwise let through.

set(TVSIM_INCLUDE_TREES ${PROJECT_BINARY_DIR}/include-trees CACHE INTERNAL "")

# tvsim_module(<module> [EXTRA_DIRS d...] [PUBLIC deps...] [PRIVATE deps...])
function(tvsim_module module)
  cmake_parse_arguments(M "" "" "EXTRA_DIRS;PUBLIC;PRIVATE" ${ARGN})
  set(src ${PROJECT_SOURCE_DIR}/engine/${module})
  set(tree ${TVSIM_INCLUDE_TREES}/${module})
  file(MAKE_DIRECTORY ${tree}/engine)
  file(CREATE_LINK ${src} ${tree}/engine/${module} SYMBOLIC)
  file(GLOB srcs CONFIGURE_DEPENDS ${src}/*.cc)
  foreach(d IN LISTS M_EXTRA_DIRS)
    file(GLOB s CONFIGURE_DEPENDS ${src}/${d}/*.cc)
    list(APPEND srcs ${s})
  endforeach()
  set(target tvsim_${module})
  if(srcs)
    add_library(${target} STATIC ${srcs})
    set_property(GLOBAL APPEND PROPERTY TVSIM_LIBTVSIM_PARTS ${target})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${tree}>)
    target_link_libraries(${target} PUBLIC ${M_PUBLIC} PRIVATE tvsim_warnings ${M_PRIVATE})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${tree}>)
    target_link_libraries(${target} INTERFACE ${M_PUBLIC})
  endif()
endfunction()

# api: compiled from engine/api/tvsim; its include root is engine/api (so <tvsim/...>).
file(GLOB api_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/tvsim/*.cc)
add_library(tvsim_api STATIC ${api_srcs})
target_include_directories(tvsim_api PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/api>)
target_link_libraries(tvsim_api PUBLIC Eigen3::Eigen PRIVATE tvsim_warnings)
set_property(GLOBAL APPEND PROPERTY TVSIM_LIBTVSIM_PARTS tvsim_api)

tvsim_module(core PUBLIC tvsim_api PRIVATE ${CMAKE_DL_LIBS})
tvsim_module(spec PUBLIC tvsim_core)
tvsim_module(xml PUBLIC tvsim_core PRIVATE tinyxml2::tinyxml2 fmt::fmt)
tvsim_module(scene PUBLIC tvsim_spec PRIVATE tvsim_xml fmt::fmt)
if(mujoco_FOUND)
  # MuJoCo's headers at build time; the library itself is loaded when an MJCF model is
  # first imported (engine/import/mujoco/mujoco_library.h), so nothing tvsim ships needs it.
  tvsim_module(import EXTRA_DIRS mujoco PUBLIC tvsim_spec PRIVATE tvsim_xml fmt::fmt urdfdom::urdfdom_model)
  target_include_directories(tvsim_import SYSTEM PRIVATE $<TARGET_PROPERTY:mujoco::mujoco,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(tvsim_import PRIVATE TVSIM_HAVE_MUJOCO=1
    TVSIM_MUJOCO_SONAME="$<TARGET_SONAME_FILE_NAME:mujoco::mujoco>")
else()
  tvsim_module(import PUBLIC tvsim_spec PRIVATE tvsim_xml fmt::fmt urdfdom::urdfdom_model)
endif()
tvsim_module(analytic PUBLIC tvsim_spec PRIVATE fmt::fmt)
tvsim_module(physics EXTRA_DIRS effectors PUBLIC tvsim_spec PRIVATE tvsim::bullet fmt::fmt)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)  # Debian's libhdf5-dev (serial)
tvsim_module(io PUBLIC tvsim_core nlohmann_json::nlohmann_json Threads::Threads PRIVATE fmt::fmt PkgConfig::HDF5)
add_subdirectory(render)
tvsim_module(sim PUBLIC tvsim_io tvsim_spec tvsim_analytic PRIVATE tvsim_physics fmt::fmt ${CMAKE_DL_LIBS})
tvsim_module(campaign PUBLIC tvsim_scene tvsim_sim tvsim_io PRIVATE tvsim_xml fmt::fmt Boost::headers)

target_compile_definitions(tvsim_sim PRIVATE TVSIM_VERSION="${PROJECT_VERSION}" TVSIM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# data_dir(): share/tvsim relative to the installed libtvsim.so, else the source tree.
file(RELATIVE_PATH tvsim_data_from_lib ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/tvsim)
target_compile_definitions(tvsim_sim PRIVATE TVSIM_DATA_DIR_FROM_LIB="${tvsim_data_from_lib}"
                                             TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# testing: the plugin test kit; its public header is engine/testing/tvsim/testing.h (<tvsim/testing.h>).
tvsim_module(testing PUBLIC tvsim_api PRIVATE tvsim_sim tvsim_scene tvsim_io tvsim::controllers nlohmann_json::nlohmann_json)
target_include_directories(tvsim_testing PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/testing>)
