file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER app_srcs EXCLUDE REGEX "main\\.cc$")
set(tree ${TVSIM_INCLUDE_TREES}/app)
file(MAKE_DIRECTORY ${tree}/engine)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${tree}/engine/app SYMBOLIC)
add_library(tvsim_app STATIC ${app_srcs})
target_include_directories(tvsim_app PUBLIC $<BUILD_INTERFACE:${tree}>)
target_compile_definitions(tvsim_app PRIVATE TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tvsim_app
  PUBLIC tvsim_campaign tvsim_scene tvsim_xml tvsim_import tvsim_sim tvsim_render tvsim_io tvsim_physics tvsim_analytic
         tvsim::controllers CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE tvsim_warnings fmt::fmt)
add_executable(tvsim main.cc)
target_link_libraries(tvsim PRIVATE tvsim_app tvsim_warnings)
# Plugins resolve tvsim's API symbols against the executable.
set_target_properties(tvsim PROPERTIES ENABLE_EXPORTS ON RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
