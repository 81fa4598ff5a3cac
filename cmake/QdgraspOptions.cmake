# QdgraspOptions.cmake: warning flags for qdgrasp's own code. Programs and tests take them from
# the qdgrasp_program_options INTERFACE target (never exported); compiled components through
# qdgrasp_component_warnings(). Consumers of the installed package keep their own warnings.
# (-march=native, when QDGRASP_NATIVE_ARCH is ON, travels with qdgrasp::core instead: see the
# top-level CMakeLists.txt for why it must reach every translation unit.)
set(QDGRASP_WARNINGS
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
if(QDGRASP_NATIVE_ARCH)
  # GCC 12 reports false positives inside its own AVX-512 intrinsics once Eigen's packets are
  # inlined (-Wmaybe-uninitialized on '__Y', -Warray-bounds on fixed-size vectors: the known
  # Eigen / GCC 12 interaction). The ASan + UBSan preset checks the same code for real bounds
  # and initialisation errors.
  list(APPEND QDGRASP_WARNINGS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-array-bounds>)
endif()

add_library(qdgrasp_program_options INTERFACE)
target_compile_options(qdgrasp_program_options INTERFACE ${QDGRASP_WARNINGS})

function(qdgrasp_component_warnings target)
  target_compile_options(${target} PRIVATE ${QDGRASP_WARNINGS})
endfunction()

# Components compiled in src/ append themselves here (exported and linked by qdgrasp::qdgrasp).
set(QDGRASP_COMPONENT_TARGETS "")
