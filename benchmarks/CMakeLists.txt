# Benchmark programs: they print figures (JSON lines) and never assert on time.
find_package(CLI11 REQUIRED)

add_executable(qdgrasp_bench_qd qd/bench_qd.cpp)
target_link_libraries(qdgrasp_bench_qd PRIVATE qdgrasp::core CLI11::CLI11 qdgrasp_program_options)
install(TARGETS qdgrasp_bench_qd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(qdgrasp_bench_collision eval/bench_collision.cpp)
target_link_libraries(qdgrasp_bench_collision PRIVATE qdgrasp::pipeline CLI11::CLI11 qdgrasp_program_options)
install(TARGETS qdgrasp_bench_collision RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(qdgrasp_bench_eval eval/bench_eval.cpp)
target_link_libraries(qdgrasp_bench_eval PRIVATE qdgrasp::io CLI11::CLI11 qdgrasp_program_options)
install(TARGETS qdgrasp_bench_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(qdgrasp_bench_io io/bench_io.cpp)
target_link_libraries(qdgrasp_bench_io PRIVATE qdgrasp::io CLI11::CLI11 qdgrasp_program_options)
install(TARGETS qdgrasp_bench_io RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(qdgrasp_bench_prior prior/bench_prior.cpp)
target_link_libraries(qdgrasp_bench_prior PRIVATE qdgrasp::pipeline CLI11::CLI11 qdgrasp_program_options)
install(TARGETS qdgrasp_bench_prior RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Eigen's SelfAdjointEigenSolver against LAPACKE + OpenBLAS for CMA-ES's eigendecomposition
# (built only where LAPACKE and OpenBLAS are installed; not installed).
find_library(QDGRASP_LAPACKE_LIBRARY lapacke)
find_library(QDGRASP_OPENBLAS_LIBRARY openblas)
find_path(QDGRASP_LAPACKE_INCLUDE lapacke.h)
if(QDGRASP_LAPACKE_LIBRARY AND QDGRASP_OPENBLAS_LIBRARY AND QDGRASP_LAPACKE_INCLUDE)
  add_executable(qdgrasp_bench_eigh qd/bench_eigh.cpp)
  target_include_directories(qdgrasp_bench_eigh PRIVATE ${QDGRASP_LAPACKE_INCLUDE})
  target_link_libraries(qdgrasp_bench_eigh PRIVATE qdgrasp::core qdgrasp_program_options
    ${QDGRASP_LAPACKE_LIBRARY} ${QDGRASP_OPENBLAS_LIBRARY})
endif()
