# Compiled back-ends of qdgrasp, one folder per module (src/<module>/). Each adds a library
# qdgrasp_<component> (alias qdgrasp::<component>, exported) and appends it to
# QDGRASP_COMPONENT_TARGETS so the umbrella target and the install export pick it up.
# The QD core (include/qdgrasp/qd) is header-only and has no compiled part.

# ---- qdgrasp::geometry: mesh loading (assimp), object URDFs (urdfdom), built-in objects -----
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)

add_library(qdgrasp_geometry
  geometry/mesh_io.cpp
  geometry/object_loader.cpp
  geometry/builtin_objects.cpp)
add_library(qdgrasp::geometry ALIAS qdgrasp_geometry)
set_target_properties(qdgrasp_geometry PROPERTIES EXPORT_NAME geometry POSITION_INDEPENDENT_CODE ON)
target_link_libraries(qdgrasp_geometry
  PUBLIC qdgrasp_core
  PRIVATE assimp::assimp urdfdom::urdfdom_model)
qdgrasp_component_warnings(qdgrasp_geometry)

set(QDGRASP_COMPONENT_TARGETS qdgrasp_geometry PARENT_SCOPE)
