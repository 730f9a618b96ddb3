cmake_minimum_required(VERSION 3.25)
# RelWithDebInfo with line tables only (-g1): backtraces and sanitizer reports keep
# file:line, and objects are a tenth of the size of -g's, so building and linking the
# suite is much faster. (A build directory's first configure sets it; -D overrides it.)
set(CMAKE_C_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
project(tvsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(TVSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TVSIM_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(TVSIM_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(TVSIM_PYTHON "Build the Python package tvsim (pybind11, python3-dev)" ON)
include(GNUInstallDirs)

# Warnings for the project's own targets only (never for dependencies' headers).
add_library(tvsim_warnings INTERFACE)
target_compile_options(tvsim_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(TVSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz, clang only): a build directory of its own (build-fuzz, see
# scripts/fuzz.sh) in which all of tvsim is compiled with coverage instrumentation and
# AddressSanitizer + UndefinedBehaviorSanitizer, so the fuzzers reach past the reader.
option(TVSIM_FUZZ "Build the libFuzzer targets (needs clang; instruments this whole build)" OFF)
if(TVSIM_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies: all Debian packages, all imported targets ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(tinyxml2 9 REQUIRED CONFIG)  # the XML parser (engine/xml only)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED CONFIG)
# Boost.Math's distributions (header-only; engine/campaign's study statistics: Student t quantiles)
find_package(Boost 1.74 REQUIRED)
# MJCF import reads models through MuJoCo's own compiler: optional, off when libmujoco is absent.
option(TVSIM_WITH_MUJOCO "Import MJCF models with MuJoCo (libmujoco-dev) when it is found" ON)
if(TVSIM_WITH_MUJOCO)
  find_package(mujoco CONFIG QUIET)
endif()

# Bullet's headers must see BT_USE_DOUBLE_PRECISION everywhere they are included;
# the pkg-config target carries it as a compile definition.
add_library(tvsim::bullet INTERFACE IMPORTED)
target_link_libraries(tvsim::bullet INTERFACE PkgConfig::BULLET)
target_compile_definitions(tvsim::bullet INTERFACE BT_USE_DOUBLE_PRECISION)

# libtvsim.so exports only what is marked TVSIM_API (engine/api/tvsim/export.h): the plugin
# API, the test kit, the command's entry point and what the Python package's extension calls
# (docs/architecture.md, "One shared library").
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
add_subdirectory(engine)
add_subdirectory(controllers)
add_subdirectory(engine/app)
unset(CMAKE_CXX_VISIBILITY_PRESET)
unset(CMAKE_VISIBILITY_INLINES_HIDDEN)
# The Python package (engine/python). Not in sanitizer builds: an extension built with
# ASan needs the sanitizer's runtime loaded before the interpreter starts (LD_PRELOAD), and
# CPython's own allocations, which it never frees at exit, then read as leaks; the same
# engine is tested under the sanitizers through its C++ tests.
if(TVSIM_PYTHON AND (TVSIM_SANITIZE OR TVSIM_FUZZ))
  message(STATUS "tvsim: the Python package is not built in sanitizer builds (see CMakeLists.txt)")
  set(TVSIM_PYTHON OFF)
endif()
if(TVSIM_PYTHON)
  # The system interpreter (Debian's /usr/bin/python3) unless told otherwise: the package
  # is built for it and shipped for it.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 REQUIRED CONFIG)
  add_subdirectory(engine/python)
endif()
# libtvsim.so, install rules, the CMake package (find_package(tvsim)) and the .deb.
include(cmake/tvsim_install.cmake)

if(TVSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  add_subdirectory(tests)
endif()
if(TVSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(tests/bench)
endif()
