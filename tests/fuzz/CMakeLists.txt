# libFuzzer targets for the scene and sweep parsers (clang only); see tests/fuzz/README.md.
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DTVSIM_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_scene fuzz_sweep
# The parsers' sources are compiled here again with coverage instrumentation
# (-fsanitize=fuzzer-no-link) and AddressSanitizer + UndefinedBehaviorSanitizer, so the
# rest of the build is unaffected.
option(TVSIM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(NOT TVSIM_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "TVSIM_FUZZ needs clang (CXX=clang++); the fuzz targets are not built")
  return()
endif()

set(root ${PROJECT_SOURCE_DIR})
file(GLOB fuzz_parser_srcs CONFIGURE_DEPENDS
  ${root}/engine/api/tvsim/*.cc ${root}/engine/spec/*.cc ${root}/engine/scene/*.cc)
list(APPEND fuzz_parser_srcs ${root}/engine/campaign/sweep.cc)
set(fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

add_library(tvsim_fuzz_parsers STATIC ${fuzz_parser_srcs})
target_include_directories(tvsim_fuzz_parsers PUBLIC ${TVSIM_INCLUDE_TREES}/core ${TVSIM_INCLUDE_TREES}/spec
  ${TVSIM_INCLUDE_TREES}/scene ${TVSIM_INCLUDE_TREES}/campaign ${root}/engine/api)
target_compile_options(tvsim_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link ${fuzz_flags})
target_link_libraries(tvsim_fuzz_parsers PUBLIC Eigen3::Eigen fmt::fmt tinyxml2::tinyxml2)

foreach(t scene sweep)
  add_executable(fuzz_${t} fuzz_${t}.cc)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${fuzz_flags})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE tvsim_fuzz_parsers tvsim_warnings)
endforeach()
