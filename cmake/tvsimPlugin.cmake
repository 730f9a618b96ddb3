# tvsim_add_plugin(NAME SOURCES...): a controller plugin, lib<NAME>.so, built the way tvsim
# loads it: a MODULE library against tvsim::plugin (the API headers, Eigen and libtvsim),
# C++20, position independent, every symbol hidden but the TVSIM_PLUGIN entry point, and
# no undefined symbol left (an API function the plugin calls must exist in libtvsim).
# Name the file in a scene: <plugin library="path/to/libNAME.so"/>.
function(tvsim_add_plugin name)
  if(NOT ARGN)
    message(FATAL_ERROR "tvsim_add_plugin(${name}): no sources given")
  endif()
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE tvsim::plugin)
  target_compile_features(${name} PRIVATE cxx_std_20)
  set_target_properties(${name} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  # (Not in tvsim's own clang sanitizer builds: the executable brings the runtime.)
  if(NOT ((TVSIM_SANITIZE OR TVSIM_FUZZ) AND CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
    target_link_options(${name} PRIVATE LINKER:--no-undefined)
  endif()
endfunction()
