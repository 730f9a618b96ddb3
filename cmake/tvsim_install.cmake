# libtvsim.so, the install rules, the CMake package and the Debian package.
#
#   cmake --install build [--prefix DIR]    bin/tvsim, lib/libtvsim.so, include/tvsim/*.h,
#                                           lib/cmake/tvsim/ (find_package(tvsim CONFIG)),
#                                           share/tvsim/{scenes,assets,examples,docs,README.md},
#                                           share/doc/tvsim/ (README.md; docs, scenes, examples link to share/tvsim),
#                                           lib/python3/dist-packages/tvsim/ (engine/python)
#   (cd build && cpack -G DEB)              tvsim_<version>_<arch>.deb of the same files under /usr
#
# Installed paths are relative to the prefix (the executable's RUNPATH, the package
# config, tvsim's data directory), so any prefix works and the tree can be moved.

# ---- libtvsim.so: every engine module, the built-in controllers and the command's code.
# The modules stay static libraries (the per-module include trees keep the layering);
# the shared library is made of their objects, so nothing is compiled twice.
get_property(tvsim_parts GLOBAL PROPERTY TVSIM_LIBTVSIM_PARTS)
list(REMOVE_DUPLICATES tvsim_parts)
set(tvsim_objects)
foreach(part IN LISTS tvsim_parts)
  list(APPEND tvsim_objects $<TARGET_OBJECTS:${part}>)
endforeach()
add_library(tvsim_shared SHARED ${tvsim_objects})
# The parts' own dependencies (Bullet, tinyxml2, OSMesa, ...); their objects are already in.
target_link_libraries(tvsim_shared PRIVATE ${tvsim_parts})
target_link_libraries(tvsim_shared PUBLIC Eigen3::Eigen)
target_include_directories(tvsim_shared PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/api>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/testing>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tvsim_shared PUBLIC cxx_std_20)
set_target_properties(tvsim_shared PROPERTIES
  OUTPUT_NAME tvsim EXPORT_NAME libtvsim
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Every symbol resolved at link time, except in clang's sanitizer builds, whose shared
# libraries leave the sanitizer runtime to the executable that loads them.
if(NOT ((TVSIM_SANITIZE OR TVSIM_FUZZ) AND CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
  target_link_options(tvsim_shared PRIVATE LINKER:--no-undefined)
endif()

# What an outside project links (also in the build tree, for tests of the package itself).
add_library(tvsim_plugin_interface INTERFACE)
target_link_libraries(tvsim_plugin_interface INTERFACE tvsim_shared)
set_target_properties(tvsim_plugin_interface PROPERTIES EXPORT_NAME plugin)
add_library(tvsim_testing_interface INTERFACE)
target_link_libraries(tvsim_testing_interface INTERFACE tvsim_shared)
set_target_properties(tvsim_testing_interface PROPERTIES EXPORT_NAME testing)
add_library(tvsim::plugin ALIAS tvsim_plugin_interface)
add_library(tvsim::testing ALIAS tvsim_testing_interface)
add_library(tvsim::libtvsim ALIAS tvsim_shared)
include(${CMAKE_CURRENT_LIST_DIR}/tvsimPlugin.cmake)

# ---- install
file(RELATIVE_PATH tvsim_lib_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(tvsim PROPERTIES INSTALL_RPATH "$ORIGIN/${tvsim_lib_from_bin}")
install(TARGETS tvsim tvsim_shared tvsim_plugin_interface tvsim_testing_interface
        EXPORT tvsimTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB tvsim_api_headers ${PROJECT_SOURCE_DIR}/engine/api/tvsim/*.h)
install(FILES ${tvsim_api_headers} ${PROJECT_SOURCE_DIR}/engine/testing/tvsim/testing.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tvsim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes ${PROJECT_SOURCE_DIR}/assets
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tvsim
        PATTERN "*.py" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tvsim/examples
        PATTERN "build*" EXCLUDE PATTERN "__pycache__" EXCLUDE)
# The documents: share/tvsim holds README.md and docs/ beside scenes/ and examples/, the
# repository's layout, so every relative link between them works there; share/doc/tvsim
# holds README.md and links docs/, scenes/, examples/ to share/tvsim, so the same links work
# from the README where Debian users look for it.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/tvsim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DATADIR}/tvsim)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(RELATIVE_PATH tvsim_doc_to_data /${CMAKE_INSTALL_DOCDIR} /${CMAKE_INSTALL_DATADIR}/tvsim)
foreach(d docs scenes examples)
  install(CODE "file(MAKE_DIRECTORY \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
file(CREATE_LINK ${tvsim_doc_to_data}/${d} \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}/${d}\" SYMBOLIC)")
endforeach()

set(tvsim_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/tvsim)
install(EXPORT tvsimTargets NAMESPACE tvsim:: DESTINATION ${tvsim_cmake_dir})
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/tvsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tvsimConfig.cmake
  INSTALL_DESTINATION ${tvsim_cmake_dir}
  PATH_VARS CMAKE_INSTALL_DATADIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tvsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tvsimConfig.cmake ${PROJECT_BINARY_DIR}/tvsimConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/tvsimPlugin.cmake
        DESTINATION ${tvsim_cmake_dir})

# ---- the Debian package: cpack -G DEB in the build directory.
set(CPACK_PACKAGE_NAME tvsim)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "simulator for the control of systems whose parameters vary in time, with a plugin SDK")
set(CPACK_PACKAGE_DESCRIPTION
    "tvsim runs XML scenes on Bullet's multibody dynamics in double precision, with controller
plugins, analytic twins of the plants, logs, plots and offscreen frames. This package holds the
tvsim command, libtvsim, the plugin API headers, the plugin test kit, the CMake package
(find_package(tvsim)), the Python package tvsim (for python3), the built-in scenes and
example projects in C++ and Python.")
set(CPACK_PACKAGE_CONTACT "tvsim maintainers <tvsim@example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Shared-library dependencies come from dpkg-shlibdeps; what it cannot see is listed:
# PLplot's cairo driver (loaded at run time) and Eigen (the API headers use it).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${PROJECT_BINARY_DIR})
set(CPACK_DEBIAN_PACKAGE_DEPENDS "plplot-driver-cairo, libeigen3-dev")
# The Python package's extension is built for one interpreter version (its ABI), and its
# arrays are numpy's.
if(TVSIM_PYTHON)
  math(EXPR tvsim_py_next "${Python_VERSION_MINOR} + 1")
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS
         ", python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}), python3 (<< ${Python_VERSION_MAJOR}.${tvsim_py_next}), python3-numpy")
endif()
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "cmake, g++")
# MuJoCo only imports MJCF models and is loaded when one is (engine/import/mujoco/mujoco_library.h).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libmujoco2.2.2, ffmpeg, libgtest-dev")
set(CPACK_GENERATOR DEB)
include(CPack)
