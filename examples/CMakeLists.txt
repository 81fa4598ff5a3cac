# Thin example programs over the library.
add_executable(qdgrasp_example_lp_sphere lp_sphere_cma_mae.cpp)
target_link_libraries(qdgrasp_example_lp_sphere PRIVATE qdgrasp::core qdgrasp_program_options)
