find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(qdgrasp_catch_main STATIC catch_main.cpp)
target_link_libraries(qdgrasp_catch_main PUBLIC Catch2::Catch2)

# One test file per header of include/qdgrasp/qd (docs/style.md point 11), plus conformance
# batteries run on every archive and emitter type.
add_executable(qdgrasp_test_qd
  qd/test_rng.cpp
  qd/test_grid_cells.cpp
  qd/test_cvt_cells.cpp
  qd/test_archive.cpp
  qd/test_archive_conformance.cpp
  qd/test_replacement.cpp
  qd/test_selectors.cpp
  qd/test_bandit.cpp
  qd/test_surrogate.cpp
  qd/test_variation.cpp
  qd/test_cma_es.cpp
  qd/test_emitters.cpp
  qd/test_scheduler.cpp
  qd/test_stop_observers.cpp
  qd/test_algorithms.cpp
  common/test_error.cpp)
target_link_libraries(qdgrasp_test_qd PRIVATE qdgrasp::core qdgrasp_catch_main qdgrasp_program_options)
catch_discover_tests(qdgrasp_test_qd)

# Geometry layer: meshes, objects, samples, ray casts (links the compiled qdgrasp::geometry).
add_executable(qdgrasp_test_geometry
  geometry/test_triangle_mesh.cpp
  geometry/test_mesh_io.cpp
  geometry/test_object_model.cpp
  geometry/test_builtin_objects.cpp
  geometry/test_surface_samples.cpp
  geometry/test_ray_cast.cpp
  geometry/test_convex_decomposition.cpp
  geometry/test_shared_assets.cpp)
target_link_libraries(qdgrasp_test_geometry PRIVATE qdgrasp::geometry qdgrasp_catch_main qdgrasp_program_options)
# Tests may use ../shared/assets through a path ($QDGRASP_ASSETS overrides); they skip cleanly
# when it is absent. Never copied into the repository.
target_compile_definitions(qdgrasp_test_geometry PRIVATE
  QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
catch_discover_tests(qdgrasp_test_geometry)

# Hands: URDF models, FK, description files and presets.
add_executable(qdgrasp_test_gripper
  gripper/test_hand_model.cpp
  gripper/test_gripper.cpp
  gripper/test_shared_grippers.cpp)
target_link_libraries(qdgrasp_test_gripper PRIVATE qdgrasp::gripper qdgrasp_catch_main qdgrasp_program_options)
target_compile_definitions(qdgrasp_test_gripper PRIVATE
  QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
catch_discover_tests(qdgrasp_test_gripper)

# Evaluator: the FCL overlap pre-check, the Bullet and MuJoCo back-ends.
add_executable(qdgrasp_test_eval eval/test_collision_check.cpp eval/test_bullet_evaluator.cpp
  eval/test_mujoco_evaluator.cpp)
target_link_libraries(qdgrasp_test_eval PRIVATE qdgrasp::eval qdgrasp_catch_main qdgrasp_program_options)
target_compile_definitions(qdgrasp_test_eval PRIVATE
  QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
catch_discover_tests(qdgrasp_test_eval)
# The MuJoCo back-end's internals (its support search), with MuJoCo only.
if(QDGRASP_MUJOCO_TARGET)
  add_executable(qdgrasp_test_mujoco_internals eval/test_manifold_contacts.cpp)
  target_include_directories(qdgrasp_test_mujoco_internals PRIVATE ${PROJECT_SOURCE_DIR}/src/eval/mujoco)
  target_include_directories(qdgrasp_test_mujoco_internals SYSTEM PRIVATE ${QDGRASP_MUJOCO_INCLUDE})
  target_link_libraries(qdgrasp_test_mujoco_internals PRIVATE qdgrasp::eval ${QDGRASP_MUJOCO_TARGET} qdgrasp_catch_main
    qdgrasp_program_options)
  target_compile_definitions(qdgrasp_test_mujoco_internals PRIVATE
    QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
  catch_discover_tests(qdgrasp_test_mujoco_internals)
endif()

# Priors: the pose formulas (golden values of protocol 6.3 and 6.5).
add_executable(qdgrasp_test_prior prior/test_pose_formulas.cpp prior/test_genome.cpp prior/test_priors.cpp)
target_link_libraries(qdgrasp_test_prior PRIVATE qdgrasp::prior qdgrasp_catch_main qdgrasp_program_options)
target_compile_definitions(qdgrasp_test_prior PRIVATE
  QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
catch_discover_tests(qdgrasp_test_prior)

# The grasp-search pipeline (prior + evaluator + QD algorithm).
add_executable(qdgrasp_test_pipeline pipeline/test_grasp_search.cpp)
target_link_libraries(qdgrasp_test_pipeline PRIVATE qdgrasp::pipeline qdgrasp_catch_main qdgrasp_program_options)
catch_discover_tests(qdgrasp_test_pipeline)

# Datasets and metrics (io): coverage and reference sets.
add_executable(qdgrasp_test_io io/test_coverage.cpp io/test_run_config.cpp io/test_evaluation_table.cpp
  io/test_rewrite_schedule.cpp io/test_checkpoint.cpp)
target_link_libraries(qdgrasp_test_io PRIVATE qdgrasp::io qdgrasp_catch_main qdgrasp_program_options)
target_compile_definitions(qdgrasp_test_io PRIVATE QDGRASP_DEFAULT_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")
catch_discover_tests(qdgrasp_test_io)

# The consumer project builds against the *installed* package (tests/consumer).
add_test(NAME consumer_of_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DQDGRASP_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DQDGRASP_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DQDGRASP_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DQDGRASP_CONFIG=$<CONFIG>
    "-DQDGRASP_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DQDGRASP_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_of_installed_package PROPERTIES TIMEOUT 600)

# The examples are programs a user copies; running them keeps them working (when built).
if(TARGET qdgrasp_example_custom_prior)
  add_test(NAME example_custom_prior COMMAND qdgrasp_example_custom_prior)
  add_test(NAME example_lp_sphere_cma_mae COMMAND qdgrasp_example_lp_sphere)
  add_test(NAME example_custom_evaluator COMMAND qdgrasp_example_custom_evaluator)
endif()
# The Python module (python/): pytest on Debian's python3 with the build tree on PYTHONPATH.
if(TARGET qdgrasp_python)
  execute_process(COMMAND ${QDGRASP_PYTHON_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE no_pytest
                  OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest EQUAL 0)
    add_test(NAME python_bindings
      COMMAND ${QDGRASP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_bindings PROPERTIES
      ENVIRONMENT "PYTHONPATH=${QDGRASP_PYTHON_DIR};QDGRASP_PYTHON=${QDGRASP_PYTHON_EXECUTABLE};QDGRASP_PROGRAM=$<$<TARGET_EXISTS:qdgrasp>:$<TARGET_FILE:qdgrasp>>;QDGRASP_LP_EXAMPLE=$<$<TARGET_EXISTS:qdgrasp_example_lp_sphere>:$<TARGET_FILE:qdgrasp_example_lp_sphere>>")
    # The Python examples a user copies, run small (examples/python/).
    set(_examples ${PROJECT_SOURCE_DIR}/examples/python)
    foreach(example IN ITEMS "custom_prior.py;200" "custom_evaluator.py;100"
                             "search_and_read.py;${CMAKE_CURRENT_BINARY_DIR}/python_example_run;100")
      list(GET example 0 script)
      list(REMOVE_AT example 0)
      string(REPLACE ".py" "" name ${script})
      add_test(NAME example_python_${name} COMMAND ${QDGRASP_PYTHON_EXECUTABLE} ${_examples}/${script} ${example})
      set_tests_properties(example_python_${name} PROPERTIES ENVIRONMENT "PYTHONPATH=${QDGRASP_PYTHON_DIR}")
    endforeach()
    # `cmake --install` puts the module in <prefix>/lib/python3.X/site-packages: install this build
    # into a scratch prefix and import it from there, with nothing of the build tree on the path.
    add_test(NAME python_install
      COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/python_install
              -DPYTHON=${QDGRASP_PYTHON_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/python/install_check.cmake)
  else()
    message(STATUS "qdgrasp: the Python module's tests need python3-pytest and python3-numpy")
  endif()
endif()

if(TARGET qdgrasp)
  # Debian's python3 with python3-h5py reads grasps.h5 back with the ACRONYM loaders' statements.
  find_program(QDGRASP_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(QDGRASP_H5PY_PYTHON "")
  if(QDGRASP_PYTHON3)
    execute_process(COMMAND ${QDGRASP_PYTHON3} -c "import h5py, numpy" RESULT_VARIABLE no_h5py OUTPUT_QUIET ERROR_QUIET)
    if(no_h5py EQUAL 0)
      set(QDGRASP_H5PY_PYTHON ${QDGRASP_PYTHON3})
    endif()
  endif()
  add_test(NAME qdgrasp_program_end_to_end
    COMMAND ${CMAKE_COMMAND} -DQDGRASP=$<TARGET_FILE:qdgrasp> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_work
            -DPYTHON=${QDGRASP_H5PY_PYTHON} -DCHECK_H5=${CMAKE_CURRENT_SOURCE_DIR}/cli/check_acronym.py
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_test.cmake)
  if(QDGRASP_H5PY_PYTHON)
    # Hostile and extreme inputs: exit 2, a message naming the file, field or value, nothing left behind.
    add_test(NAME qdgrasp_hostile_inputs
      COMMAND ${QDGRASP_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hostile.py $<TARGET_FILE:qdgrasp>
              ${CMAKE_CURRENT_BINARY_DIR}/hostile_work)
    # A full disk (a small tmpfs, when this user may mount one), a file-size limit, an unwritable
    # folder, two runs on one --out: an error naming the file, whole files, --resume completes.
    add_test(NAME qdgrasp_run_faults
      COMMAND ${QDGRASP_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_faults.py $<TARGET_FILE:qdgrasp>
              ${CMAKE_CURRENT_BINARY_DIR}/faults_work)
    set_tests_properties(qdgrasp_run_faults PROPERTIES TIMEOUT 1200)  # 86 s alone; a margin for a loaded machine
    # SIGKILL at random moments, then --resume: the same dataset as the run never interrupted.
    add_test(NAME qdgrasp_run_resume_after_kill
      COMMAND ${QDGRASP_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_resume.py $<TARGET_FILE:qdgrasp>
              ${CMAKE_CURRENT_BINARY_DIR}/resume_work 10)
    set_tests_properties(qdgrasp_run_resume_after_kill PROPERTIES TIMEOUT 1200)  # a margin for a loaded machine
    # qdgrasp dataset in local processes: two at once on one folder, SIGKILL mid-job + --resume,
    # a broken object among good ones, refusals.
    add_test(NAME qdgrasp_dataset_local
      COMMAND ${QDGRASP_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_dataset.py $<TARGET_FILE:qdgrasp>
              ${CMAKE_CURRENT_BINARY_DIR}/dataset_work)
    set_tests_properties(qdgrasp_dataset_local PROPERTIES TIMEOUT 600)
    # A dataset as a Slurm job array on a localhost cluster equals the one-process dataset, also
    # after a cancelled and resubmitted task (skipped, exit 77, where slurmd cannot start).
    add_test(NAME qdgrasp_dataset_slurm_array
      COMMAND ${QDGRASP_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_dataset.py $<TARGET_FILE:qdgrasp>
              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_work)
    set_tests_properties(qdgrasp_dataset_slurm_array PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  endif()
endif()

# The benchmark scripts that judge the search (benchmarks/search/targets.py: issue 14's targets)
# on run folders made by hand, with the standard library only.
find_program(QDGRASP_BENCH_PYTHON python3)
if(QDGRASP_BENCH_PYTHON)
  add_test(NAME benchmark_targets_script
    COMMAND ${QDGRASP_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/test_targets.py)
endif()

# The fuzz targets' seeds and every input a fuzzer found (tests/fuzz/regressions/<target>/),
# replayed by the same harnesses without libFuzzer: a crash or an error that is not a
# qdgrasp::Error fails the test (tests/fuzz/README.md).
foreach(name IN ITEMS run_config tables mesh object urdf hdf5)
  add_executable(qdgrasp_fuzz_replay_${name} fuzz/fuzz_${name}.cpp fuzz/replay_main.cpp)
  target_link_libraries(qdgrasp_fuzz_replay_${name} PRIVATE qdgrasp::qdgrasp qdgrasp_program_options)
  add_test(NAME fuzz_regressions_${name}
    COMMAND qdgrasp_fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/${name}
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name})
  # The regressions hold files on which assimp and libhdf5 hang: their reader processes are
  # stopped after 5 s (common/isolated.hpp).
  set_tests_properties(fuzz_regressions_${name} PROPERTIES ENVIRONMENT "QDGRASP_READER_TIMEOUT=5")
endforeach()
target_link_libraries(qdgrasp_fuzz_replay_hdf5 PRIVATE PkgConfig::QDGRASP_HDF5)  # fuzz_hdf5.cpp's libhdf5_alone
