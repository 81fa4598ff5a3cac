cmake_minimum_required(VERSION 3.25)

# One version source: include/qdgrasp/version.hpp.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/qdgrasp/version.hpp" _qdgrasp_version_header)
string(REGEX MATCH "QDGRASP_VERSION_MAJOR ([0-9]+)" _ "${_qdgrasp_version_header}")
set(_qdgrasp_major "${CMAKE_MATCH_1}")
string(REGEX MATCH "QDGRASP_VERSION_MINOR ([0-9]+)" _ "${_qdgrasp_version_header}")
set(_qdgrasp_minor "${CMAKE_MATCH_1}")
string(REGEX MATCH "QDGRASP_VERSION_PATCH ([0-9]+)" _ "${_qdgrasp_version_header}")
set(_qdgrasp_patch "${CMAKE_MATCH_1}")

project(qdgrasp
  VERSION "${_qdgrasp_major}.${_qdgrasp_minor}.${_qdgrasp_patch}"
  DESCRIPTION "Quality-Diversity 6-DoF grasp dataset generation"
  LANGUAGES CXX)

set(QDGRASP_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
option(QDGRASP_BUILD_TESTS "Build the test suite" ${QDGRASP_IS_TOP_LEVEL})
option(QDGRASP_BUILD_BENCHMARKS "Build the benchmark programs" ${QDGRASP_IS_TOP_LEVEL})
option(QDGRASP_BUILD_EXAMPLES "Build the example programs" ${QDGRASP_IS_TOP_LEVEL})
option(QDGRASP_NATIVE_ARCH "Compile qdgrasp's own programs with -march=native" OFF)
option(QDGRASP_BUILD_PYTHON "Build the Python module (when python3-dev and pybind11-dev are found)" ${QDGRASP_IS_TOP_LEVEL})
option(QDGRASP_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; the fuzz preset)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(QdgraspOptions)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)

# ---- qdgrasp::core: the header-only QD core (Eigen + nanoflann only) -------------------------
add_library(qdgrasp_core INTERFACE)
add_library(qdgrasp::core ALIAS qdgrasp_core)
set_target_properties(qdgrasp_core PROPERTIES EXPORT_NAME core)
target_compile_features(qdgrasp_core INTERFACE cxx_std_20)
target_include_directories(qdgrasp_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(qdgrasp_core INTERFACE Eigen3::Eigen nanoflann::nanoflann)
# No fused multiply-add contraction of a * b + c (GCC contracts by default once -march allows
# FMA): results stay the same with and without QDGRASP_NATIVE_ARCH, and where fidelity needs the
# seed's own rounding (numpy evaluates without FMA: the normal rule's near-ties between coplanar
# V-HACD faces, prior/prior.hpp) it is reproduced to the bit. Travels with qdgrasp::core, as the
# header-only parts compile in every consumer.
target_compile_options(qdgrasp_core INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(QDGRASP_NATIVE_ARCH)
  # Eigen sizes its alignment (fixed-size members, heap blocks) by the SIMD width of the
  # compiling flags, so every translation unit that sees qdgrasp types must use the same -march:
  # the flag travels with qdgrasp::core, to the compiled components and to consumers of the
  # installed package alike. (A 16-byte compromise was tried and rejected: with 16-byte heap
  # blocks under AVX-512, Eigen's reductions peel by the actual address, and runs stop being
  # reproducible.)
  target_compile_options(qdgrasp_core INTERFACE -march=native)
endif()

# ---- compiled back-ends (Bullet, FCL, assimp, urdfdom, HDF5) land in src/ ---------------------
add_subdirectory(src)

# ---- qdgrasp::qdgrasp: the umbrella target --------------------------------------------------
add_library(qdgrasp_qdgrasp INTERFACE)
add_library(qdgrasp::qdgrasp ALIAS qdgrasp_qdgrasp)
set_target_properties(qdgrasp_qdgrasp PROPERTIES EXPORT_NAME qdgrasp)
target_link_libraries(qdgrasp_qdgrasp INTERFACE qdgrasp_core ${QDGRASP_COMPONENT_TARGETS})

# ---- install and package --------------------------------------------------------------------
install(DIRECTORY include/qdgrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/qdgrasp)
install(TARGETS qdgrasp_core qdgrasp_qdgrasp ${QDGRASP_COMPONENT_TARGETS}
  EXPORT qdgraspTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(QDGRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/qdgrasp)
install(EXPORT qdgraspTargets NAMESPACE qdgrasp:: DESTINATION ${QDGRASP_CMAKE_DIR})
configure_package_config_file(cmake/qdgraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/qdgraspConfig.cmake
  INSTALL_DESTINATION ${QDGRASP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/qdgraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/qdgraspConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/qdgraspConfigVersion.cmake
  DESTINATION ${QDGRASP_CMAKE_DIR})

# ---- programs, tests and benchmarks only when qdgrasp is the top-level project ----------------
if(QDGRASP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(QDGRASP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(QDGRASP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(QDGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QDGRASP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
