# engine/python: the Python package `tvsim` (docs/python.md). The only module that uses
# pybind11 and Python's headers. Its extension, tvsim._core, links libtvsim.so like the
# tvsim command does, and the package's Python sources sit beside it:
#   build tree   ${PROJECT_BINARY_DIR}/python/tvsim/   (PYTHONPATH=<build>/python)
#   installed    <prefix>/${TVSIM_PYTHON_INSTALL_DIR}/tvsim/  (the .deb: /usr/lib/python3/dist-packages)
set(tree ${TVSIM_INCLUDE_TREES}/python)
file(MAKE_DIRECTORY ${tree}/engine)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${tree}/engine/python SYMBOLIC)

set(TVSIM_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/tvsim CACHE INTERNAL "")
file(GLOB python_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
pybind11_add_module(tvsim_python MODULE NO_EXTRAS ${python_srcs})
set_target_properties(tvsim_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${TVSIM_PYTHON_PACKAGE_DIR})
# The engine's headers through the module include trees it may use (the layering test
# checks the includes); the code itself is libtvsim's.
set(python_trees)
foreach(mod IN ITEMS core spec xml scene import analytic physics io render sim campaign app)
  list(APPEND python_trees ${TVSIM_INCLUDE_TREES}/${mod})
endforeach()
target_include_directories(tvsim_python PRIVATE ${tree} ${python_trees} ${PROJECT_SOURCE_DIR}/engine/api
                                                ${PROJECT_SOURCE_DIR}/engine/testing)
target_link_libraries(tvsim_python PRIVATE tvsim_shared tvsim_warnings nlohmann_json::nlohmann_json)

# The package's Python sources, copied next to the extension at build time.
file(GLOB python_pkg CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tvsim/*.py)
set(python_copies)
foreach(f IN LISTS python_pkg)
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${TVSIM_PYTHON_PACKAGE_DIR}/${n}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${TVSIM_PYTHON_PACKAGE_DIR}/${n}
                     DEPENDS ${f} VERBATIM)
  list(APPEND python_copies ${TVSIM_PYTHON_PACKAGE_DIR}/${n})
endforeach()
add_custom_target(tvsim_python_sources ALL DEPENDS ${python_copies})
add_dependencies(tvsim_python tvsim_python_sources)

# Installed beside the system interpreter's packages (Debian: /usr/lib/python3/dist-packages),
# finding libtvsim.so relative to itself.
set(TVSIM_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the tvsim package is installed, relative to the prefix")
file(RELATIVE_PATH lib_from_pkg ${CMAKE_INSTALL_PREFIX}/${TVSIM_PYTHON_INSTALL_DIR}/tvsim ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(tvsim_python PROPERTIES INSTALL_RPATH "$ORIGIN/${lib_from_pkg}")
install(TARGETS tvsim_python LIBRARY DESTINATION ${TVSIM_PYTHON_INSTALL_DIR}/tvsim)
install(FILES ${python_pkg} DESTINATION ${TVSIM_PYTHON_INSTALL_DIR}/tvsim)
