# Compiled back-ends of qdgrasp, one folder per module (src/<module>/). Each adds a library
# qdgrasp_<component> (alias qdgrasp::<component>, exported) and appends it to
# QDGRASP_COMPONENT_TARGETS so the umbrella target and the install export pick it up.
# The QD core (include/qdgrasp/qd) is header-only and has no compiled part.

# qdgrasp_add_component(<name> SOURCES ... [PUBLIC ...] [PRIVATE ...]): library qdgrasp_<name>,
# alias and export name qdgrasp::<name>, warnings on, appended to QDGRASP_COMPONENT_TARGETS.
function(qdgrasp_add_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(qdgrasp_${name} ${ARG_SOURCES})
  add_library(qdgrasp::${name} ALIAS qdgrasp_${name})
  set_target_properties(qdgrasp_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(qdgrasp_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  qdgrasp_component_warnings(qdgrasp_${name})
  set(QDGRASP_COMPONENT_TARGETS ${QDGRASP_COMPONENT_TARGETS} qdgrasp_${name} PARENT_SCOPE)
endfunction()

# ---- qdgrasp::geometry: mesh loading (assimp), object URDFs (urdfdom), built-in objects -----
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)

# Bullet's HACD (libbullet-extras-dev) is a standalone library in double precision; it does not
# pull in Bullet's LinearMath, so it cannot clash with the float / double choice of the evaluator.
find_library(QDGRASP_HACD_LIBRARY HACD REQUIRED)
find_path(QDGRASP_BULLET_INCLUDE HACD/hacdHACD.h PATH_SUFFIXES bullet REQUIRED)

qdgrasp_add_component(geometry
  SOURCES geometry/mesh_io.cpp geometry/object_loader.cpp geometry/builtin_objects.cpp
          geometry/convex_decomposition.cpp
  PUBLIC qdgrasp_core
  PRIVATE assimp::assimp urdfdom::urdfdom_model ${QDGRASP_HACD_LIBRARY})
target_include_directories(qdgrasp_geometry SYSTEM PRIVATE ${QDGRASP_BULLET_INCLUDE})

# ---- qdgrasp::gripper: hand URDFs (urdfdom), description files (yaml-cpp), FK, presets ------
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)  # summary.json (io/run_folder)

qdgrasp_add_component(gripper
  SOURCES gripper/hand_model.cpp gripper/hand_loader.cpp gripper/gripper_loader.cpp
  PUBLIC qdgrasp_geometry
  PRIVATE urdfdom::urdfdom_model yaml-cpp)
target_compile_definitions(qdgrasp_gripper PRIVATE
  QDGRASP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  QDGRASP_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/qdgrasp")

# ---- qdgrasp::prior: the genome -> grasp mappers ----------------------------------------------
qdgrasp_add_component(prior
  SOURCES prior/priors.cpp
  PUBLIC qdgrasp_gripper)

# ---- qdgrasp::eval: the Evaluator interface, the FCL pre-check, the Bullet back-end ----------
find_package(fcl REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian ships Bullet twice: single precision (pkg-config `bullet`) and double precision
# (`bullet-float64`, libraries suffixed -float64, BT_USE_DOUBLE_PRECISION). Double is the
# default: it is what pybullet uses (protocol 2), and the measurements in README.md show what
# float would gain. btScalar stays inside src/eval/bullet/, so the choice never reaches users.
option(QDGRASP_BULLET_DOUBLE "Link the double-precision Bullet build (bullet-float64)" ON)
if(QDGRASP_BULLET_DOUBLE)
  pkg_check_modules(QDGRASP_BULLET REQUIRED IMPORTED_TARGET bullet-float64)
else()
  pkg_check_modules(QDGRASP_BULLET REQUIRED IMPORTED_TARGET bullet)
endif()

# MuJoCo (Debian's libmujoco-dev), the second engine: optional. Without it the build has the
# Bullet engine only and `--engine mujoco` says what is missing (src/eval/mujoco/unavailable.cpp).
option(QDGRASP_WITH_MUJOCO "Build the MuJoCo physics back-end when libmujoco-dev is found" ON)
# Found by header and library rather than Debian's mujocoConfig.cmake, whose target names an
# include folder of libqhull-dev that the package does not pull in.
if(QDGRASP_WITH_MUJOCO)
  find_path(QDGRASP_MUJOCO_INCLUDE mujoco/mujoco.h)
  find_library(QDGRASP_MUJOCO_LIBRARY mujoco)
  if(QDGRASP_MUJOCO_INCLUDE AND QDGRASP_MUJOCO_LIBRARY)
    message(STATUS "qdgrasp: MuJoCo found (${QDGRASP_MUJOCO_LIBRARY}): engine 'mujoco' enabled")
  else()
    message(STATUS "qdgrasp: MuJoCo not found (install libmujoco-dev): engine 'mujoco' disabled")
  endif()
else()
  message(STATUS "qdgrasp: QDGRASP_WITH_MUJOCO=OFF: engine 'mujoco' disabled")
endif()
if(QDGRASP_WITH_MUJOCO AND QDGRASP_MUJOCO_INCLUDE AND QDGRASP_MUJOCO_LIBRARY)
  set(QDGRASP_MUJOCO_SOURCES eval/mujoco/mujoco_evaluator.cpp eval/mujoco/scene.cpp eval/mujoco/manifold_contacts.cpp)
  set(QDGRASP_MUJOCO_TARGET ${QDGRASP_MUJOCO_LIBRARY})
  set(QDGRASP_MUJOCO_TARGET ${QDGRASP_MUJOCO_LIBRARY} PARENT_SCOPE)  # tests/ builds the internals' test
else()
  set(QDGRASP_MUJOCO_SOURCES eval/mujoco/unavailable.cpp)
  set(QDGRASP_MUJOCO_TARGET "")
endif()

qdgrasp_add_component(eval
  SOURCES eval/evaluator.cpp eval/engines.cpp eval/fcl/collision_check.cpp eval/bullet/bullet_evaluator.cpp eval/bullet/bullet_options.cpp
          eval/bullet/free_closing.cpp eval/bullet/pybullet_shapes.cpp eval/bullet/scene.cpp eval/bullet/workspace.cpp
          ${QDGRASP_MUJOCO_SOURCES}
  PUBLIC qdgrasp_prior
  PRIVATE fcl PkgConfig::QDGRASP_BULLET ${QDGRASP_MUJOCO_TARGET})
if(QDGRASP_MUJOCO_TARGET)
  target_include_directories(qdgrasp_eval SYSTEM PRIVATE ${QDGRASP_MUJOCO_INCLUDE})
endif()

# ---- qdgrasp::pipeline: a grasp-search run (prior + evaluator + QD algorithm), names ----------
qdgrasp_add_component(pipeline
  SOURCES pipeline/grasp_search.cpp pipeline/methods.cpp pipeline/cells.cpp pipeline/resolve.cpp
  PUBLIC qdgrasp_eval)

# ---- qdgrasp::io: datasets users load (ACRONYM HDF5) ----------------------------------------
# Through pkg-config (Debian's hdf5.pc) rather than FindHDF5, whose checks need the C language in
# every project that links a static qdgrasp.
pkg_check_modules(QDGRASP_HDF5 REQUIRED IMPORTED_TARGET GLOBAL hdf5)
find_library(QDGRASP_HDF5_CPP_LIBRARY NAMES hdf5_cpp hdf5_serial_cpp HINTS ${QDGRASP_HDF5_LIBRARY_DIRS} REQUIRED)
qdgrasp_add_component(io
  SOURCES io/acronym_writer.cpp io/coverage.cpp io/run_config.cpp io/plots.cpp io/scene_writer.cpp io/export.cpp
          io/evaluation_table.cpp io/seed_scene.cpp io/checkpoint.cpp io/dataset.cpp io/file_lock.cpp io/atomic_write.cpp
          io/run_folder.cpp
  PUBLIC qdgrasp_pipeline
  PRIVATE ${QDGRASP_HDF5_CPP_LIBRARY} PkgConfig::QDGRASP_HDF5 yaml-cpp assimp::assimp nlohmann_json::nlohmann_json)

set(QDGRASP_COMPONENT_TARGETS ${QDGRASP_COMPONENT_TARGETS} PARENT_SCOPE)
