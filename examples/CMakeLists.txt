# Thin example programs over the library.
add_executable(qdgrasp_example_lp_sphere lp_sphere_cma_mae.cpp)
target_link_libraries(qdgrasp_example_lp_sphere PRIVATE qdgrasp::core qdgrasp_program_options)

add_executable(qdgrasp_example_custom_prior custom_prior.cpp)
target_link_libraries(qdgrasp_example_custom_prior PRIVATE qdgrasp::prior qdgrasp_program_options)

add_executable(qdgrasp_example_custom_evaluator custom_evaluator.cpp)
target_link_libraries(qdgrasp_example_custom_evaluator PRIVATE qdgrasp::eval qdgrasp_program_options)

# The qdgrasp program (run, evaluate, list).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
add_executable(qdgrasp qdgrasp/main.cpp qdgrasp/run.cpp qdgrasp/evaluate.cpp qdgrasp/run_files.cpp qdgrasp/list.cpp
  qdgrasp/dataset.cpp)
target_link_libraries(qdgrasp PRIVATE qdgrasp::io CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp
  qdgrasp_program_options)
install(TARGETS qdgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
