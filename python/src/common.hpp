// What the binding files of the Python module share: hands and objects as Python holds them,
// numpy <-> pose conversions, and the outcome arrays of a batch. Poses are (N, 7) arrays
// x, y, z, qx, qy, qz, qw (formats.md), in the object's COM frame unless a function takes `frame`.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/eval/evaluator.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::python {

namespace py = pybind11;

/// A loaded hand and the spec it came from (what a run's config.yaml records as `hand`).
struct HandRef {
  std::shared_ptr<const gripper::Gripper> ptr;
  std::string spec;
};
/// A loaded object, its spec and the options it was loaded with (config.yaml's object keys).
struct ObjectRef {
  std::shared_ptr<const geometry::ObjectModel> ptr;
  std::string spec;
  double mass = 0.0, density = 0.0, scale = 1.0;
};

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

[[nodiscard]] geometry::Frame frame_of(const std::string& name);
/// Rows of an (N, cols) array (cols < 0: any width), checked; `what` names the argument.
[[nodiscard]] std::size_t rows_of(const Array& a, py::ssize_t cols, const char* what);
/// Row `row` of an (N, 7) pose array; the quaternion must be of unit length.
[[nodiscard]] geometry::Isometry3 pose_of(const double* p, std::size_t row);
void put_pose(double* out, const geometry::Isometry3& t);
[[nodiscard]] py::array_t<double> pose_array(const geometry::Isometry3& t);
[[nodiscard]] std::vector<std::string> joint_names(const gripper::Gripper& g);
/// A 3-vector as a (3,) array, and any 3-value array-like as a vector (`what` names it in errors).
[[nodiscard]] py::array_t<double> array3(const Eigen::Vector3d& v);
[[nodiscard]] Eigen::Vector3d vector3(const py::handle& o, const char* what);
/// The outcome arrays of a batch (docs/python.md "Outcome arrays").
[[nodiscard]] py::dict outcome_arrays(const std::vector<eval::EvaluationResult>& results,
                                      const std::vector<prior::Grasp>& grasps, std::size_t dof);

void bind_scene(py::module_& m);   // scene.cpp: hands, objects, priors, evaluators (and Python ones)
void bind_search(py::module_& m);  // search.cpp: run, read_grasps, coverage
void bind_qd(py::module_& m);      // qd.cpp: the QD core on its own (qdgrasp.qd)

}  // namespace qdgrasp::python
