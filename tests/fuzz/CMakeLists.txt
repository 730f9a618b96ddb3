# libFuzzer targets (clang only); see tests/fuzz/README.md.
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DTVSIM_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_scene fuzz_sweep fuzz_world
# With TVSIM_FUZZ the top-level CMakeLists.txt compiles all of tvsim in that build directory
# with coverage instrumentation (-fsanitize=fuzzer-no-link), AddressSanitizer and
# UndefinedBehaviorSanitizer; the targets here add libFuzzer's main.
if(NOT TVSIM_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "TVSIM_FUZZ needs clang (CXX=clang++); the fuzz targets are not built")
  return()
endif()

add_executable(fuzz_scene fuzz_scene.cc)
target_link_libraries(fuzz_scene PRIVATE tvsim_scene tvsim_warnings)
add_executable(fuzz_sweep fuzz_sweep.cc)
target_link_libraries(fuzz_sweep PRIVATE tvsim_campaign tvsim_warnings)
# Past the reader: the world built from the fuzzed scene, its controllers initialised, the
# cameras checked, a few steps taken.
add_executable(fuzz_world fuzz_world.cc)
target_link_libraries(fuzz_world PRIVATE tvsim_sim tvsim_scene tvsim_render tvsim::controllers tvsim_warnings)
target_include_directories(fuzz_world PRIVATE ${PROJECT_SOURCE_DIR})  # controllers/builtin.h
# The readers of run directories (report, plot, the campaign page) on hostile run directories.
add_executable(fuzz_rundir fuzz_rundir.cc)
target_link_libraries(fuzz_rundir PRIVATE tvsim_app tvsim_warnings)
target_include_directories(fuzz_rundir PRIVATE ${PROJECT_SOURCE_DIR})  # tests/common/rundir_mutation.h
foreach(t fuzz_scene fuzz_sweep fuzz_world fuzz_rundir)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()

# Each target once over the repository's seeds, with its dictionary and the sanitizers'
# options of scripts/fuzz.sh: a dictionary libFuzzer cannot parse, or a leak at exit, stops
# the fuzzing stage of CI before it fuzzes anything, so the suite catches it first.
foreach(t scene sweep world rundir)
  set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${t}.dict)
  if(t STREQUAL "world")
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict)
  endif()
  add_test(NAME fuzz_seeds.${t}
    COMMAND fuzz_${t} -dict=${dict} -runs=0 -timeout=60
      -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/seeds-${t}-
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  set_tests_properties(fuzz_seeds.${t} PROPERTIES LABELS unit ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endforeach()
