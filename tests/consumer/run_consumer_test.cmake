# Installs the qdgrasp build tree into a scratch prefix, then configures, builds and runs the
# consumer project against that prefix only (CMAKE_PREFIX_PATH), proving the exported package
# works without the source tree.
file(REMOVE_RECURSE "${QDGRASP_WORK_DIR}")
set(prefix "${QDGRASP_WORK_DIR}/prefix")
set(build "${QDGRASP_WORK_DIR}/build")

function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "step failed (${result}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

set(config_args "")
if(QDGRASP_CONFIG)
  set(config_args --config "${QDGRASP_CONFIG}")
endif()
run_step(${CMAKE_COMMAND} --install "${QDGRASP_BINARY_DIR}" --prefix "${prefix}" ${config_args})
# The consumer compiles and links with the same flags as the build under test (a sanitizer
# build's static libraries need the sanitizer runtime at link time).
run_step(${CMAKE_COMMAND} -S "${QDGRASP_CONSUMER_SOURCE}" -B "${build}" -G Ninja
         -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
         "-DCMAKE_CXX_FLAGS=${QDGRASP_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${QDGRASP_LINKER_FLAGS}")
run_step(${CMAKE_COMMAND} --build "${build}")
run_step("${build}/consumer")
