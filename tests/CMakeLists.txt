include(GoogleTest)
set(TVSIM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR})

function(tvsim_test_suite name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/common/temp_root.cc)
  target_link_libraries(${name} PRIVATE tvsim_app GTest::gtest_main GTest::gmock tvsim_warnings fmt::fmt ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # tests/...
  target_compile_definitions(${name} PRIVATE
    TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TVSIM_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    TVSIM_BINARY="$<TARGET_FILE:tvsim>"
    TVSIM_EXAMPLE_PLUGIN="$<TARGET_FILE:tvsim_example_plugin>"
    TVSIM_WRONG_VERSION_PLUGIN="$<TARGET_FILE:tvsim_wrong_version_plugin>"
    TVSIM_HOSTILE_PLUGIN="$<TARGET_FILE:tvsim_hostile_plugin>"
    TVSIM_SHADOW_PLUGIN="$<TARGET_FILE:tvsim_shadow_plugin>")
  # NO_PRETTY_VALUES: a value-parameterized test is named by its name generator alone
  # (Suite.Test/drchubo), without the "# GetParam() = ..." that gtest lists after it.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES LABELS ${dir})
endfunction()

# An external controller plugin, built as a shared library the way a user would.
add_library(tvsim_example_plugin MODULE plugin/example_plugin.cc)
# Only the API folder on the include path: the API headers must be self-contained.
target_include_directories(tvsim_example_plugin PRIVATE ${PROJECT_SOURCE_DIR}/engine/api)
target_link_libraries(tvsim_example_plugin PRIVATE Eigen3::Eigen tvsim_warnings)
foreach(p wrong_version hostile shadow)
  add_library(tvsim_${p}_plugin MODULE plugin/${p}_plugin.cc)
  target_include_directories(tvsim_${p}_plugin PRIVATE ${PROJECT_SOURCE_DIR}/engine/api)
  target_link_libraries(tvsim_${p}_plugin PRIVATE Eigen3::Eigen tvsim_warnings)
endforeach()

tvsim_test_suite(tvsim_unit_tests unit)
tvsim_test_suite(tvsim_analytic_tests analytic tvsim::bullet)
tvsim_test_suite(tvsim_e2e_tests e2e)
tvsim_test_suite(tvsim_soak_tests soak)
# Imported models (URDF, MJCF): mapping, errors, and the comparison with MuJoCo, the
# models' reference (only when tvsim was built with MuJoCo).
if(mujoco_FOUND)
  tvsim_test_suite(tvsim_import_tests import tvsim::bullet tinyxml2::tinyxml2 mujoco::mujoco)
  target_compile_definitions(tvsim_import_tests PRIVATE TVSIM_HAVE_MUJOCO=1)
else()
  tvsim_test_suite(tvsim_import_tests import tvsim::bullet tinyxml2::tinyxml2)
endif()
add_dependencies(tvsim_import_tests tvsim)
# The plugin test kit as a plugin author uses it: <tvsim/testing.h> only (no engine/ path
# on the include path), linked against libtvsim through tvsim::testing.
add_executable(tvsim_kit_tests kit/kit_test.cc common/temp_root.cc)
target_link_libraries(tvsim_kit_tests PRIVATE tvsim::testing GTest::gtest_main GTest::gmock tvsim_warnings)
target_compile_definitions(tvsim_kit_tests PRIVATE
  TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TVSIM_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  TVSIM_EXAMPLE_PLUGIN="$<TARGET_FILE:tvsim_example_plugin>")
add_dependencies(tvsim_kit_tests tvsim_example_plugin)
gtest_discover_tests(tvsim_kit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kit)

if(TARGET tvsim_e2e_tests)
  add_dependencies(tvsim_e2e_tests tvsim tvsim_example_plugin tvsim_wrong_version_plugin tvsim_hostile_plugin
                   tvsim_shadow_plugin)
endif()
# The layering rules over the include graph (the build enforces the engine modules; this
# also covers third-party headers in default include paths).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layering COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layering.py ${PROJECT_SOURCE_DIR})
# ...and that the build itself refuses an include across a boundary: these objects are
# built with a module's own include directories and must fail to find the header.
foreach(probe physics_includes_sim:tvsim_physics controllers_include_physics:tvsim_controllers)
  string(REPLACE ":" ";" probe ${probe})
  list(GET probe 0 src)
  list(GET probe 1 module)
  add_library(layering_probe_${src} OBJECT EXCLUDE_FROM_ALL layering/${src}.cc)
  target_include_directories(layering_probe_${src} PRIVATE $<TARGET_PROPERTY:${module},INCLUDE_DIRECTORIES>)
  add_test(NAME layering_enforced_by_build.${src}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layering_probe_${src})
  set_tests_properties(layering_enforced_by_build.${src} PROPERTIES
                       PASS_REGULAR_EXPRESSION "engine/[a-z]+/[a-z_]+\\.h: No such file|'engine/[a-z]+/[a-z_]+\\.h' file not found")  # gcc, clang
endforeach()
# Logs and reports as tools and people open them: pandas, numpy and h5py read the logs
# (Debian's python3 with python3-pandas, -numpy, -h5py), headless chromium loads the reports.
find_program(TVSIM_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(TVSIM_DEBIAN_PYTHON3)
  add_test(NAME log_tools COMMAND ${TVSIM_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tools/log_tools_test.py
           $<TARGET_FILE:tvsim> ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/scenes/outputs.xml ${CMAKE_CURRENT_BINARY_DIR}/log_tools)
  add_test(NAME report_browser COMMAND ${TVSIM_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_browser_test.py
           $<TARGET_FILE:tvsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
  set_tests_properties(report_browser PROPERTIES TIMEOUT 120)
endif()
# (Debian's /usr/bin/python3 when there is one: the harness needs only its standard library.)
if(TVSIM_DEBIAN_PYTHON3)
  set(tvsim_docs_python ${TVSIM_DEBIAN_PYTHON3})
else()
  set(tvsim_docs_python Python3::Interpreter)
endif()
# The documents are tests (docs/testing.md): every command README.md, docs/, scenes/ and
# examples/ show runs against this build, every results table is regenerated (the campaign
# shortened), every link resolves in the source tree and in an installed tree.
add_test(NAME docs.commands COMMAND ${tvsim_docs_python} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py
         --tvsim $<TARGET_FILE:tvsim> --build ${PROJECT_BINARY_DIR} --exclude docs/results.md)
# The sanitizer build (clang, -O1) runs every command for memory errors and undefined
# behaviour; its figures are not held to the tables, which the regular build regenerates:
# another compiler's rounding may move a chattering figure's last printed digit.
if(TVSIM_SANITIZE)
  set(tvsim_docs_figures --labels-only)
endif()
add_test(NAME docs.results COMMAND ${tvsim_docs_python} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py
         --tvsim $<TARGET_FILE:tvsim> ${tvsim_docs_figures} docs/results.md)
# ... and the test of the documents can fail: each rule broken on purpose (no tvsim needed).
add_test(NAME docs.harness COMMAND ${tvsim_docs_python} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs_test.py)
set_tests_properties(docs.commands docs.results docs.harness PROPERTIES TIMEOUT 900 LABELS docs)
add_subdirectory(fuzz)

# The Python package (engine/python): its pytest suite (tests/python) and the example
# project's (examples/python), run by the interpreter the package is built for (Debian's
# /usr/bin/python3 with python3-pytest and python3-numpy) on the build tree's package.
if(TVSIM_PYTHON)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE tvsim_pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(tvsim_pytest_rc EQUAL 0)
    file(GLOB tvsim_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
    set(tvsim_python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "TVSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                         "TVSIM_BIN=$<TARGET_FILE:tvsim>")
    foreach(f IN LISTS tvsim_python_tests)
      get_filename_component(n ${f} NAME_WE)
      # A temporary directory of its own per file: ctest runs them in parallel.
      file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python-tmp)
      add_test(NAME python.${n} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
               --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python-tmp/${n} ${f}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(python.${n} PROPERTIES ENVIRONMENT "${tvsim_python_env}")
    endforeach()
    add_test(NAME python.example COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
             --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python-tmp/example ${PROJECT_SOURCE_DIR}/examples/python
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.example PROPERTIES ENVIRONMENT "${tvsim_python_env}")
  else()
    message(WARNING "tvsim: ${Python_EXECUTABLE} lacks pytest or numpy (Debian: python3-pytest python3-numpy); "
                    "the Python package's tests are not run")
  endif()
endif()
