# Built-in controllers. They see Eigen, the plugin API (engine/api/tvsim) and the
# Eigen-only core (attitude kinematics), never Bullet or the scene reader.
file(GLOB ctl_srcs CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/basic/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/attitude/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/manipulator/*.cc)
add_library(tvsim_controllers STATIC ${ctl_srcs})
target_include_directories(tvsim_controllers PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine/api)
target_link_libraries(tvsim_controllers PUBLIC tvsim_core PRIVATE tvsim_warnings)
add_library(tvsim::controllers ALIAS tvsim_controllers)
