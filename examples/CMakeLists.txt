# An out-of-tree tvsim plugin project: a controller, its plugin library and its tests.
# It needs only an installed tvsim (the .deb, or `cmake --install` to any prefix):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<tvsim's prefix>   # not needed for /usr
#   cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.25)
project(tvsim_dob_example LANGUAGES CXX)

find_package(tvsim CONFIG REQUIRED)  # tvsim::plugin, tvsim::testing, tvsim_add_plugin()
find_package(GTest REQUIRED)

# The controller's code, shared by the plugin and the tests.
add_library(dob_core STATIC src/dob_controller.cc)
target_include_directories(dob_core PUBLIC src)
target_link_libraries(dob_core PUBLIC tvsim::plugin)
set_target_properties(dob_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(dob_core PRIVATE -Wall -Wextra -Wpedantic)

# The plugin tvsim loads: libdob_controller.so.
tvsim_add_plugin(dob_controller src/plugin.cc)
target_link_libraries(dob_controller PRIVATE dob_core)

# Tests with tvsim's test kit: the controller swapped into tvsim's installed single-link
# scene, on the analytic and the Bullet plant, against a PD baseline.
enable_testing()
add_executable(dob_tests tests/dob_test.cc)
target_link_libraries(dob_tests PRIVATE dob_core tvsim::testing GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(dob_tests)

# The plugin as a scene uses it, through the installed command.
add_test(NAME cli_check COMMAND tvsim::tvsim check ${CMAKE_CURRENT_SOURCE_DIR}/scenes/single_link_dob.xml
         --set plugin=$<TARGET_FILE:dob_controller> --allow-root $<TARGET_FILE_DIR:dob_controller> --load-plugins)
add_test(NAME cli_run COMMAND tvsim::tvsim run ${CMAKE_CURRENT_SOURCE_DIR}/scenes/single_link_dob.xml
         --set plugin=$<TARGET_FILE:dob_controller> --allow-root $<TARGET_FILE_DIR:dob_controller>
         --out ${CMAKE_CURRENT_BINARY_DIR}/runs/single_link_dob --quiet --no-plots)
