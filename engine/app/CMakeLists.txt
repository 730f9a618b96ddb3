file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER app_srcs EXCLUDE REGEX "main\\.cc$")
add_library(tvsim_app STATIC ${app_srcs})
target_include_directories(tvsim_app PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine/api)
target_link_libraries(tvsim_app PUBLIC tvsim::engine tvsim::controllers CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE tvsim_warnings)
add_executable(tvsim main.cc)
target_link_libraries(tvsim PRIVATE tvsim_app tvsim_warnings)
# Plugins resolve tvsim's API symbols against the executable.
set_target_properties(tvsim PROPERTIES ENABLE_EXPORTS ON RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
