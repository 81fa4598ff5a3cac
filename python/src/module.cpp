// The Python module qdgrasp._qdgrasp (pybind11): hands, objects, priors and batch evaluation with
// numpy arrays in and out. Poses are (N, 7) arrays x, y, z, qx, qy, qz, qw (formats.md), in the
// object's COM frame unless a function takes `frame`. Evaluation releases the GIL. qdgrasp's
// InvalidArgument becomes ValueError and its Error RuntimeError, with the same messages.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"
#include "qdgrasp/pipeline/resolve.hpp"
#include "qdgrasp/version.hpp"

namespace py = pybind11;
using namespace qdgrasp;

namespace {

// Python holds hands and objects by shared pointer (pybind11 holders cannot point to const).
struct HandRef {
  std::shared_ptr<const gripper::Gripper> ptr;
};
struct ObjectRef {
  std::shared_ptr<const geometry::ObjectModel> ptr;
};
using Hand = std::shared_ptr<const gripper::Gripper>;
using Object = std::shared_ptr<const geometry::ObjectModel>;
using Poses = py::array_t<double, py::array::c_style | py::array::forcecast>;

geometry::Frame frame_of(const std::string& name) {
  if (name == "com") return geometry::Frame::Com;
  if (name == "mesh") return geometry::Frame::Mesh;
  throw InvalidArgument("frame: 'mesh' or 'com', got '" + name + "'");
}

/// Rows of an (N, cols) array, checked.
std::size_t rows_of(const Poses& a, py::ssize_t cols, const char* what) {
  QDGRASP_THROW_UNLESS(a.ndim() == 2 && (cols < 0 || a.shape(1) == cols), what, ": expected an (N, ", cols,
                       ") array, got ", a.ndim(), " dimensions", a.ndim() == 2 ? " of width " : "",
                       a.ndim() == 2 ? std::to_string(a.shape(1)) : std::string());
  return std::size_t(a.shape(0));
}

geometry::Isometry3 pose_of(const double* p, std::size_t row) {
  const Eigen::Quaterniond q(p[6], p[3], p[4], p[5]);
  QDGRASP_THROW_UNLESS(std::abs(q.norm() - 1.0) < 1e-3, "poses: row ", row, ": quaternion (", p[3], ", ", p[4], ", ",
                       p[5], ", ", p[6], ") is not unit length");
  geometry::Isometry3 t = geometry::Isometry3::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return t;
}

void put_pose(double* out, const geometry::Isometry3& t) {
  const Eigen::Quaterniond q(t.rotation());
  for (int k = 0; k < 3; ++k) out[k] = t.translation()[k];
  out[3] = q.x();
  out[4] = q.y();
  out[5] = q.z();
  out[6] = q.w();
}

std::vector<std::string> joint_names(const gripper::Gripper& g) {
  std::vector<std::string> names;
  for (const auto& j : g.hand.joints) {
    if (j.movable()) names.push_back(j.name);
  }
  return names;
}

/// The outcome arrays of a batch.
py::dict outcome_arrays(const std::vector<eval::EvaluationResult>& results, const std::vector<prior::Grasp>& grasps,
                        std::size_t dof) {
  const auto n = py::ssize_t(results.size());
  py::array_t<std::int8_t> status(n);
  py::array_t<bool> valid(n), touched(n), success(n), robust(n);
  py::array_t<std::int32_t> fitness(n), synergy(n), steps(n), dr_score(n), dr_trials(n);
  py::array_t<double> poses({n, py::ssize_t(7)}), descriptor({n, py::ssize_t(3)});
  py::array_t<double> before({n, py::ssize_t(dof)}), after({n, py::ssize_t(dof)}), seconds(n);
  std::vector<std::string> messages;
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& r = results[std::size_t(i)];
    status.mutable_at(i) = std::int8_t(r.status);
    valid.mutable_at(i) = r.is_valid;
    touched.mutable_at(i) = r.touched;
    success.mutable_at(i) = r.success;
    robust.mutable_at(i) = r.robust();
    fitness.mutable_at(i) = r.fitness;
    synergy.mutable_at(i) = grasps[std::size_t(i)].synergy;
    steps.mutable_at(i) = r.steps;
    dr_score.mutable_at(i) = r.dr_score;
    dr_trials.mutable_at(i) = r.dr_trials;
    seconds.mutable_at(i) = r.time.total;
    put_pose(poses.mutable_data(i, 0), grasps[std::size_t(i)].base_pose);
    for (int k = 0; k < 3; ++k) descriptor.mutable_at(i, k) = r.descriptor[k];
    for (std::size_t j = 0; j < dof; ++j) {
      const bool has = std::size_t(r.joints_after.size()) == dof;
      before.mutable_at(i, py::ssize_t(j)) = has ? r.joints_before[Eigen::Index(j)] : std::nan("");
      after.mutable_at(i, py::ssize_t(j)) = has ? r.joints_after[Eigen::Index(j)] : std::nan("");
    }
    messages.push_back(r.message);
  }
  py::dict out;
  out["status"] = status;
  out["valid"] = valid;
  out["touched"] = touched;
  out["success"] = success;
  out["robust"] = robust;
  out["fitness"] = fitness;
  out["poses"] = poses;
  out["synergy"] = synergy;
  out["descriptor"] = descriptor;
  out["joints_before"] = before;
  out["joints_after"] = after;
  out["steps"] = steps;
  out["dr_score"] = dr_score;
  out["dr_trials"] = dr_trials;
  out["seconds"] = seconds;
  out["message"] = messages;
  return out;
}

/// The method's prior on (N, k) genomes: one request (a grasp, or why there is none) per row,
/// ids in row order, S_c drawn from `seed` as a run's seed draws it.
std::vector<eval::EvaluationRequest> map_rows(const std::string& method, const Poses& genomes, const Hand& hand,
                                              const Object& object, std::uint64_t seed) {
  const auto prior = pipeline::make_prior(pipeline::parse_method(method).prior, *hand);
  const std::size_t n = rows_of(genomes, py::ssize_t(prior->genome_size(*hand)), "genomes");
  const prior::PriorScene scene(object, seed);
  std::vector<eval::EvaluationRequest> requests(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::VectorXd> g(genomes.data(py::ssize_t(i), 0), genomes.shape(1));
    requests[i] = {prior->map(g, scene, *hand), std::uint64_t(i)};
  }
  return requests;
}

/// The grasps of mapped requests (a default grasp where the prior gave none).
std::vector<prior::Grasp> grasps_of(const std::vector<eval::EvaluationRequest>& requests) {
  std::vector<prior::Grasp> grasps(requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    if (const auto* g = std::get_if<prior::Grasp>(&requests[i].grasp)) grasps[i] = *g;
  }
  return grasps;
}

struct PyEvaluator {
  Hand hand;
  Object object;
  std::shared_ptr<const eval::Evaluator> evaluator;
  std::uint64_t seed = 0;

  py::dict evaluate(const Poses& poses, const std::optional<py::array_t<int>>& synergies, const std::string& frame,
                    unsigned threads) const {
    const std::size_t n = rows_of(poses, 7, "poses");
    QDGRASP_THROW_UNLESS(!synergies || std::size_t(synergies->size()) == n, "synergies: ", synergies ? synergies->size() : 0,
                         " values for ", n, " poses");
    const geometry::Frame from = frame_of(frame);
    std::vector<eval::EvaluationRequest> requests(n);
    std::vector<prior::Grasp> grasps(n);
    for (std::size_t i = 0; i < n; ++i) {
      grasps[i].base_pose = object->convert(pose_of(poses.data(py::ssize_t(i), 0), i), from, geometry::Frame::Com);
      if (synergies) grasps[i].synergy = synergies->at(py::ssize_t(i));
      requests[i] = {grasps[i], std::uint64_t(i)};
    }
    return run(requests, grasps, threads);
  }

  py::dict evaluate_genomes(const std::string& method, const Poses& genomes, unsigned threads) const {
    const auto requests = map_rows(method, genomes, hand, object, seed);
    return run(requests, grasps_of(requests), threads);
  }

  py::dict run(const std::vector<eval::EvaluationRequest>& requests, const std::vector<prior::Grasp>& grasps,
               unsigned threads) const {
    std::vector<eval::EvaluationResult> results;
    {
      py::gil_scoped_release free;  // the physics runs without the GIL: Python threads overlap
      results = evaluator->evaluate_batch(requests, threads);
    }
    return outcome_arrays(results, grasps, hand->hand.dof());
  }
};

}  // namespace

PYBIND11_MODULE(_qdgrasp, m) {
  m.doc() = "qdgrasp: 6-DoF grasp datasets by Quality-Diversity search with physics evaluation";
  m.attr("__version__") = std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                          std::to_string(kVersionPatch);
  // The base first: pybind11 tries the translators last-registered first.
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  std::vector<std::string> status_names;
  for (int s = 0; s <= int(eval::Status::PhysicsFailure); ++s) status_names.emplace_back(eval::to_string(eval::Status(s)));
  m.attr("STATUS_NAMES") = status_names;

  py::class_<HandRef>(m, "Hand", "A hand: a URDF plus its description (docs/grippers.md).")
      .def_property_readonly("name", [](const HandRef& g) { return g.ptr->description.name; })
      .def_property_readonly("dof", [](const HandRef& g) { return g.ptr->hand.dof(); },
                             "number of movable joints (the columns of joints_before / joints_after)")
      .def_property_readonly("joint_names", [](const HandRef& g) { return joint_names(*g.ptr); },
                             "the movable joints, in the order of the joint arrays")
      .def("__repr__", [](const HandRef& g) { return "<qdgrasp.Hand " + g.ptr->description.name + ">"; });
  m.def("load_hand", [](const std::string& spec, const std::string& assets) {
          return HandRef{std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(spec, assets))};
        },
        py::arg("spec"), py::arg("assets") = pipeline::default_assets_dir(),
        "A hand as `qdgrasp run --hand` takes it: 'builtin:parallel', a preset name (its URDF from the assets folder), "
        "or a description .yaml. Raises ValueError / RuntimeError naming the file.");

  py::class_<ObjectRef>(m, "Object", "An object: visual and collision meshes, mass, COM frame.")
      .def_property_readonly("name", [](const ObjectRef& o) { return o.ptr->name; })
      .def_property_readonly("mass", [](const ObjectRef& o) { return o.ptr->mass; }, "kg")
      .def_property_readonly("com_in_mesh", [](const ObjectRef& o) {
        return py::array_t<double>(3, o.ptr->com_in_mesh.data());
      }, "the centre of mass in the mesh-file frame (the COM frame's origin)")
      .def_property_readonly("warnings", [](const ObjectRef& o) { return o.ptr->warnings; },
                             "what the loader decided (a mass from a density, a decomposition)")
      .def("convert", [](const ObjectRef& ref, const Poses& poses, const std::string& from, const std::string& to) {
             const geometry::ObjectModel& o = *ref.ptr;
             const std::size_t n = rows_of(poses, 7, "poses");
             py::array_t<double> out({py::ssize_t(n), py::ssize_t(7)});
             for (std::size_t i = 0; i < n; ++i) {
               put_pose(out.mutable_data(py::ssize_t(i), 0),
                        o.convert(pose_of(poses.data(py::ssize_t(i), 0), i), frame_of(from), frame_of(to)));
             }
             return out;
           },
           py::arg("poses"), py::arg("from_frame"), py::arg("to_frame"),
           "(N, 7) poses from one frame ('mesh': the mesh file's, 'com') to the other")
      .def("__repr__", [](const ObjectRef& o) { return "<qdgrasp.Object " + o.ptr->name + ">"; });
  m.def("load_object",
        [](const std::string& spec, const std::string& assets, double mass, double density, double scale) {
          geometry::ObjectLoadOptions options;
          options.mass = mass;
          options.density = density;
          options.scale = geometry::Vector3::Constant(scale);
          return ObjectRef{std::make_shared<const geometry::ObjectModel>(pipeline::resolve_object(spec, assets, options))};
        },
        py::arg("spec"), py::arg("assets") = pipeline::default_assets_dir(), py::arg("mass") = 0.0,
        py::arg("density") = 0.0, py::arg("scale") = 1.0,
        "An object as `qdgrasp run --object` takes it: 'builtin:<name>', a name under <assets>/objects, an object "
        "URDF, or a mesh (mass in kg, or density in kg/m^3, and scale for a bare mesh).");

  m.def("methods", [] {
    std::vector<std::string> names;
    for (const auto& meth : pipeline::methods()) names.push_back(meth.name);
    return names;
  }, "the method names (the paper's, then qdgrasp's explore methods)");
  m.def("map_genomes",
        [](const std::string& method, const Poses& genomes, const HandRef& hand_ref, const ObjectRef& object_ref,
           std::uint64_t seed) {
          const Hand& hand = hand_ref.ptr;
          const Object& object = object_ref.ptr;
          const auto requests = map_rows(method, genomes, hand, object, seed);
          const auto n = py::ssize_t(requests.size());
          py::array_t<double> poses({n, py::ssize_t(7)});
          py::array_t<std::int32_t> synergy{n};
          py::array_t<bool> valid{n};
          std::vector<std::string> why(requests.size());
          for (py::ssize_t i = 0; i < n; ++i) {
            const auto& mapped = requests[std::size_t(i)].grasp;
            const auto* grasp = std::get_if<prior::Grasp>(&mapped);
            valid.mutable_at(i) = grasp != nullptr;
            synergy.mutable_at(i) = grasp ? grasp->synergy : -1;
            put_pose(poses.mutable_data(i, 0), grasp ? grasp->base_pose : geometry::Isometry3::Identity());
            if (!grasp) why[std::size_t(i)] = std::get<prior::Invalid>(mapped).reason;
          }
          py::dict out;
          out["poses"] = poses;
          out["synergy"] = synergy;
          out["valid"] = valid;
          out["reason"] = why;
          return out;
        },
        py::arg("method"), py::arg("genomes"), py::arg("hand"), py::arg("object"), py::arg("seed") = 0,
        "Genomes (N, k) in [-1, 1] -> the method's prior's grasps: poses (N, 7) in the COM frame, synergy, valid, "
        "and why a genome gives no grasp. `seed` draws the prior's contact points S_c (as a run's seed does).");

  py::class_<PyEvaluator>(m, "Evaluator", "Close-and-shake physics evaluation of grasps (docs/evaluator.md).")
      .def(py::init([](const HandRef& hand_ref, const ObjectRef& object_ref, const std::string& physics,
                       const std::string& engine, std::uint64_t seed, int dr_trials) {
             const Hand& hand = hand_ref.ptr;
             const Object& object = object_ref.ptr;
             eval::BulletOptions options;
             eval::apply_physics_preset(options, physics);
             options.seed = seed;
             options.domain_randomisation.trials = dr_trials;
             return PyEvaluator{hand, object, eval::make_evaluator(engine, hand, object, options), seed};
           }),
           py::arg("hand"), py::arg("object"), py::arg("physics") = "default", py::arg("engine") = "bullet",
           py::arg("seed") = 0, py::arg("dr_trials") = 0,
           "physics: 'default' (the paper's protocol) or 'fast'; engine: 'bullet', 'mujoco' or 'both'; seed: of the "
           "prior's S_c and of domain randomisation (dr_trials perturbed trials per success)")
      .def("evaluate", &PyEvaluator::evaluate, py::arg("poses"), py::arg("synergies") = std::nullopt,
           py::arg("frame") = "com", py::arg("threads") = 0,
           "Simulates (N, 7) hand-base poses (frame 'com' or 'mesh'); returns a dict of (N,) / (N, k) arrays: "
           "status (int8 into STATUS_NAMES), valid, touched, success, robust, fitness, poses (COM frame), synergy, "
           "descriptor, joints_before, joints_after, steps, dr_score, dr_trials, seconds, and message (a list). "
           "The GIL is released while it runs.")
      .def("evaluate_genomes", &PyEvaluator::evaluate_genomes, py::arg("method"), py::arg("genomes"),
           py::arg("threads") = 0,
           "Maps (N, k) genomes by the method's prior (S_c drawn from the evaluator's seed) and simulates them, as "
           "`qdgrasp evaluate --genomes` does; returns the same dict as evaluate().");
}
