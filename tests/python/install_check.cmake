# `cmake --install` of a build into a scratch prefix, then `import qdgrasp` from the prefix's
# site-packages with a clean PYTHONPATH (run by ctest as python_install).
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} OUTPUT_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${rc}")
endif()
execute_process(COMMAND ${PYTHON} -c "import sys; print(f'{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE)
set(site ${PREFIX}/lib/python${version}/site-packages)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH PYTHONPATH=${site} ${PYTHON} -c
                "import qdgrasp, sys; assert qdgrasp.__file__.startswith('${site}'), qdgrasp.__file__; h = qdgrasp.load_hand('builtin:parallel'); print(qdgrasp.__version__, h.name, qdgrasp.__file__)"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import qdgrasp from ${site} failed:\n${out}${err}")
endif()
message(STATUS "installed and imported: ${out}")
file(REMOVE_RECURSE ${PREFIX})
