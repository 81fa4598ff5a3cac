# libFuzzer targets for every parser of user input (tests/fuzz/README.md). Built by the fuzz
# preset with clang, the whole project instrumented (-fsanitize=fuzzer-no-link with ASan and
# UBSan); run by tests/fuzz/run_fuzzers.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "QDGRASP_BUILD_FUZZERS needs clang (libFuzzer): configure with the fuzz preset")
endif()
add_custom_target(qdgrasp_fuzzers)
foreach(name IN ITEMS run_config tables mesh object urdf hdf5)
  add_executable(qdgrasp_fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(qdgrasp_fuzz_${name} PRIVATE qdgrasp::qdgrasp qdgrasp_program_options)
  target_link_options(qdgrasp_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(qdgrasp_fuzzers qdgrasp_fuzz_${name})
endforeach()
# The HDF5 harness reads each file through libhdf5's C API alone too (fuzz_hdf5.cpp).
target_link_libraries(qdgrasp_fuzz_hdf5 PRIVATE PkgConfig::QDGRASP_HDF5)
