file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER app_srcs EXCLUDE REGEX "main\\.cc$")
set(tree ${TVSIM_INCLUDE_TREES}/app)
file(MAKE_DIRECTORY ${tree}/engine)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${tree}/engine/app SYMBOLIC)
add_library(tvsim_app STATIC ${app_srcs})
target_include_directories(tvsim_app PUBLIC $<BUILD_INTERFACE:${tree}>)
target_link_libraries(tvsim_app
  PUBLIC tvsim_campaign tvsim_scene tvsim_xml tvsim_import tvsim_sim tvsim_render tvsim_io tvsim_physics tvsim_analytic
         tvsim::controllers CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE tvsim_warnings fmt::fmt)
set_property(GLOBAL APPEND PROPERTY TVSIM_LIBTVSIM_PARTS tvsim_app)
# The command is main.cc over libtvsim.so (cmake/tvsim_install.cmake), against which
# plugins resolve the API's symbols.
add_executable(tvsim main.cc)
target_include_directories(tvsim PRIVATE ${tree})
target_link_libraries(tvsim PRIVATE tvsim_shared tvsim_warnings)
set_target_properties(tvsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
