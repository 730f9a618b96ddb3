# Built-in controllers, written as a plugin author writes one: they see the plugin API
# (engine/api/tvsim) and Eigen, never an engine module, Bullet or the scene reader.
file(GLOB ctl_srcs CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/basic/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/attitude/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/manipulator/*.cc)
set(tree ${TVSIM_INCLUDE_TREES}/controllers)
file(MAKE_DIRECTORY ${tree})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${tree}/controllers SYMBOLIC)
add_library(tvsim_controllers STATIC ${ctl_srcs})
target_include_directories(tvsim_controllers PUBLIC $<BUILD_INTERFACE:${tree}>)
target_link_libraries(tvsim_controllers PUBLIC tvsim_api PRIVATE tvsim_warnings)
add_library(tvsim::controllers ALIAS tvsim_controllers)
set_property(GLOBAL APPEND PROPERTY TVSIM_LIBTVSIM_PARTS tvsim_controllers)
