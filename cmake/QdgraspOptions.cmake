# QdgraspOptions.cmake: warning and architecture flags for qdgrasp's own programs and tests.
# Applied through the qdgrasp_program_options INTERFACE target, never exported, so consumers of
# the installed package keep their own flags.
add_library(qdgrasp_program_options INTERFACE)
target_compile_options(qdgrasp_program_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
if(QDGRASP_NATIVE_ARCH)
  target_compile_options(qdgrasp_program_options INTERFACE -march=native)
endif()

# Components compiled in src/ append themselves here (exported and linked by qdgrasp::qdgrasp).
set(QDGRASP_COMPONENT_TARGETS "")
