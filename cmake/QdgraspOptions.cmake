# QdgraspOptions.cmake: warning and architecture flags for qdgrasp's own programs and tests.
# Applied through the qdgrasp_program_options INTERFACE target, never exported, so consumers of
# the installed package keep their own flags.
add_library(qdgrasp_program_options INTERFACE)
target_compile_options(qdgrasp_program_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
if(QDGRASP_NATIVE_ARCH)
  target_compile_options(qdgrasp_program_options INTERFACE -march=native)
  # GCC 12 reports false positives inside its own AVX-512 intrinsics once Eigen's packets are
  # inlined (-Wmaybe-uninitialized on '__Y', -Warray-bounds on fixed-size vectors: the known
  # Eigen / GCC 12 interaction). The ASan + UBSan preset checks the same code for real bounds
  # and initialisation errors.
  target_compile_options(qdgrasp_program_options INTERFACE
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-array-bounds>)
endif()

# Components compiled in src/ append themselves here (exported and linked by qdgrasp::qdgrasp).
set(QDGRASP_COMPONENT_TARGETS "")
