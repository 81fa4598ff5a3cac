# The Python module `qdgrasp` (pybind11, Debian's pybind11-dev): built into
# <build>/python/qdgrasp/, so PYTHONPATH=<build>/python imports it from the build tree, and
# installed into the prefix's site-packages layout by `cmake --install`.
# Debian's python3 (the one with python3-h5py, python3-numpy and python3-pytest) unless told
# otherwise: a pyenv shim first on the PATH would build a module Debian's Python cannot import.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(STATUS "qdgrasp: the Python module is not built (needs python3-dev and pybind11-dev)")
  return()
endif()

pybind11_add_module(qdgrasp_python MODULE src/module.cpp src/scene.cpp src/trampolines.cpp src/search.cpp src/qd.cpp)
set_target_properties(qdgrasp_python PROPERTIES OUTPUT_NAME _qdgrasp
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/qdgrasp)
target_link_libraries(qdgrasp_python PRIVATE qdgrasp::qdgrasp qdgrasp_program_options)
# The pure-Python part beside the extension, in the build tree and installed.
configure_file(qdgrasp/__init__.py ${PROJECT_BINARY_DIR}/python/qdgrasp/__init__.py COPYONLY)
set(QDGRASP_PYTHON_DIR "${PROJECT_BINARY_DIR}/python" CACHE INTERNAL "build-tree PYTHONPATH of the module")
set(QDGRASP_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" CACHE INTERNAL "the Python the module was built for")
# The prefix's site-packages layout (lib/python3.X/site-packages, not the multiarch libdir), or
# QDGRASP_PYTHON_INSTALL_DIR relative to the prefix (e.g. lib/python3/dist-packages for Debian's /usr).
set(QDGRASP_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages" CACHE STRING
  "where cmake --install puts the qdgrasp Python package, relative to the prefix")
set(_site "${QDGRASP_PYTHON_INSTALL_DIR}/qdgrasp")
install(TARGETS qdgrasp_python LIBRARY DESTINATION ${_site})
install(FILES qdgrasp/__init__.py DESTINATION ${_site})
