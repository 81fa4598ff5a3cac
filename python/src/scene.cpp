// Hands, objects, priors and evaluators from Python, and the base classes a Python prior or
// evaluator derives from (trampolines: the search calls them as it calls the C++ ones).
#include <Eigen/Geometry>

#include <cmath>
#include <optional>
#include <variant>

#include "common.hpp"
#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/geometry/surface_samples.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"
#include "qdgrasp/pipeline/resolve.hpp"
#include "trampolines.hpp"

namespace qdgrasp::python {

geometry::Frame frame_of(const std::string& name) {
  if (name == "com") return geometry::Frame::Com;
  if (name == "mesh") return geometry::Frame::Mesh;
  throw InvalidArgument("frame: 'mesh' or 'com', got '" + name + "'");
}

std::size_t rows_of(const Array& a, py::ssize_t cols, const char* what) {
  QDGRASP_THROW_UNLESS(a.ndim() == 2 && (cols < 0 || a.shape(1) == cols), what, ": expected an (N, ",
                       cols < 0 ? std::string("k") : std::to_string(cols), ") array, got ", a.ndim(), " dimensions",
                       a.ndim() == 2 ? " of width " : "", a.ndim() == 2 ? std::to_string(a.shape(1)) : std::string());
  return std::size_t(a.shape(0));
}

geometry::Isometry3 pose_of(const double* p, std::size_t row) {
  const Eigen::Quaterniond q(p[6], p[3], p[4], p[5]);
  QDGRASP_THROW_UNLESS(std::abs(q.norm() - 1.0) < 1e-3, "poses: row ", row, ": quaternion (", p[3], ", ", p[4], ", ",
                       p[5], ", ", p[6], ") is not unit length");
  QDGRASP_THROW_UNLESS(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), "poses: row ", row,
                       ": position (", p[0], ", ", p[1], ", ", p[2], ") is not finite");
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

py::array_t<double> array3(const Eigen::Vector3d& v) { return py::array_t<double>(3, v.data()); }

Eigen::Vector3d vector3(const py::handle& o, const char* what) {
  const auto a = py::cast<Array>(o);
  QDGRASP_THROW_UNLESS(a.size() == 3, what, ": expected 3 values, got ", a.size());
  return {a.data()[0], a.data()[1], a.data()[2]};
}

py::array_t<double> pose_array(const geometry::Isometry3& t) {
  py::array_t<double> out(7);
  put_pose(out.mutable_data(), t);
  return out;
}

std::vector<std::string> joint_names(const gripper::Gripper& g) {
  std::vector<std::string> names;
  for (const auto& j : g.hand.joints) {
    if (j.movable()) names.push_back(j.name);
  }
  return names;
}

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
    const bool has = std::size_t(r.joints_after.size()) == dof && std::size_t(r.joints_before.size()) == dof;
    for (std::size_t j = 0; j < dof; ++j) {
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

std::shared_ptr<const prior::Prior> prior_of(const PriorArg& arg, const gripper::Gripper& hand) {
  if (const auto* name = std::get_if<std::string>(&arg)) {
    return pipeline::make_prior(pipeline::parse_method(*name).prior, hand);
  }
  const auto& p = std::get<std::shared_ptr<prior::Prior>>(arg);
  QDGRASP_THROW_UNLESS(p != nullptr, "prior: None");
  return p;
}

namespace {

/// The prior on (N, k) genomes: one request (a grasp, or why there is none) per row, ids in row
/// order, S_c drawn from `seed` as a run's seed draws it.
std::vector<eval::EvaluationRequest> map_rows(const PriorArg& which, const Array& genomes, const HandRef& hand,
                                              const ObjectRef& object, std::uint64_t seed) {
  const auto prior = prior_of(which, *hand.ptr);
  const std::size_t n = rows_of(genomes, py::ssize_t(prior->genome_size(*hand.ptr)), "genomes");
  const prior::PriorScene scene(object.ptr, seed);
  std::vector<eval::EvaluationRequest> requests(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::VectorXd> g(genomes.data(py::ssize_t(i), 0), genomes.shape(1));
    requests[i] = {prior->map(g, scene, *hand.ptr), std::uint64_t(i)};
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

/// qdgrasp.Evaluator: a back-end (Bullet, MuJoCo, both, or a Python CustomEvaluator) with the
/// hand and object it simulates.
struct EvaluatorHandle {
  HandRef hand;
  ObjectRef object;
  std::shared_ptr<const eval::Evaluator> evaluator;
  std::uint64_t seed = 0;
  /// A CustomEvaluator's Python object: the C++ side holds the evaluator, but its overrides live
  /// in the Python object, which must outlive this handle.
  py::object python_evaluator;

  py::dict evaluate(const Array& poses, const std::optional<py::array_t<int>>& synergies, const std::string& frame,
                    unsigned threads) const {
    const std::size_t n = rows_of(poses, 7, "poses");
    QDGRASP_THROW_UNLESS(!synergies || std::size_t(synergies->size()) == n, "synergies: ",
                         synergies ? synergies->size() : 0, " values for ", n, " poses");
    const geometry::Frame from = frame_of(frame);
    std::vector<eval::EvaluationRequest> requests(n);
    std::vector<prior::Grasp> grasps(n);
    for (std::size_t i = 0; i < n; ++i) {
      grasps[i].base_pose = object.ptr->convert(pose_of(poses.data(py::ssize_t(i), 0), i), from, geometry::Frame::Com);
      if (synergies) grasps[i].synergy = synergies->at(py::ssize_t(i));
      requests[i] = {grasps[i], std::uint64_t(i)};
    }
    return run(requests, grasps, threads);
  }

  py::dict evaluate_genomes(const PriorArg& prior, const Array& genomes, unsigned threads) const {
    const auto requests = map_rows(prior, genomes, hand, object, seed);
    return run(requests, grasps_of(requests), threads);
  }

  py::dict run(const std::vector<eval::EvaluationRequest>& requests, const std::vector<prior::Grasp>& grasps,
               unsigned threads) const {
    std::vector<eval::EvaluationResult> results;
    {
      py::gil_scoped_release free;  // the physics runs without the GIL: Python threads overlap
      results = evaluator->evaluate_batch(requests, threads);
    }
    return outcome_arrays(results, grasps, hand.ptr->hand.dof());
  }
};


}  // namespace

void bind_scene(py::module_& m) {
  std::vector<std::string> status_names;
  for (int s = 0; s <= int(eval::Status::PhysicsFailure); ++s) status_names.emplace_back(eval::to_string(eval::Status(s)));
  m.attr("STATUS_NAMES") = status_names;

  py::class_<HandRef>(m, "Hand", "A hand: a URDF plus its description (docs/grippers.md). Made by load_hand().")
      .def_property_readonly("name", [](const HandRef& g) { return g.ptr->description.name; },
                             "the description's name (e.g. panda_2f; a grasps.h5 file's /gripper/type)")
      .def_property_readonly("spec", [](const HandRef& g) { return g.spec; }, "what load_hand() was given")
      .def_property_readonly("dof", [](const HandRef& g) { return g.ptr->hand.dof(); },
                             "number of movable joints (the columns of joints_before / joints_after)")
      .def_property_readonly("joint_names", [](const HandRef& g) { return joint_names(*g.ptr); },
                             "the movable joints, in the order of the joint arrays")
      .def_property_readonly("closing_genes", [](const HandRef& g) { return g.ptr->closing_genes(); },
                             "genes after a prior's own that choose how the hand closes (synergy, spread)")
      .def_property_readonly("standoff", [](const HandRef& g) {
        return std::make_pair(g.ptr->description.standoff_min, g.ptr->description.standoff_max);
      }, "(min, max) distance of the palm from the contact point, m (the priors' d gene)")
      .def("__repr__", [](const HandRef& g) { return "<qdgrasp.Hand " + g.ptr->description.name + ">"; });
  m.def("load_hand", [](const std::string& spec, const std::string& assets) {
          return HandRef{std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(spec, assets)), spec};
        },
        py::arg("spec"), py::arg("assets") = pipeline::default_assets_dir(),
        "load_hand(spec, assets=$QDGRASP_ASSETS) -> Hand\n\nA hand as `qdgrasp run --hand` takes it: "
        "'builtin:parallel', a preset name (its URDF from the assets folder), or a description .yaml. Raises "
        "ValueError / RuntimeError naming the file, the field and the value.");

  py::class_<ObjectRef>(m, "Object", "An object: visual and collision meshes, mass, COM frame. Made by load_object().")
      .def_property_readonly("name", [](const ObjectRef& o) { return o.ptr->name; },
                             "the object's name (its file's stem, or the built-in's name)")
      .def_property_readonly("spec", [](const ObjectRef& o) { return o.spec; }, "what load_object() was given")
      .def_property_readonly("mass", [](const ObjectRef& o) { return o.ptr->mass; }, "kg")
      .def_property_readonly("load_options", [](const ObjectRef& o) {
        py::dict d;
        d["object_mass"] = o.mass;
        d["object_density"] = o.density;
        d["object_scale"] = o.scale;
        return d;
      }, "the mass, density and scale load_object() was given (a run's object_mass, object_density, object_scale)")
      .def_property_readonly("com_in_mesh", [](const ObjectRef& o) { return array3(o.ptr->com_in_mesh); },
                             "the centre of mass in the mesh-file frame (the COM frame's origin)")
      .def_property_readonly("warnings", [](const ObjectRef& o) { return o.ptr->warnings; },
                             "what the loader decided (a mass from a density, a decomposition)")
      .def_property_readonly("vertices", [](const ObjectRef& o) {
        const auto& v = o.ptr->visual.vertices;  // 3 x N, COM frame
        py::array_t<double> out({py::ssize_t(v.cols()), py::ssize_t(3)});
        for (Eigen::Index i = 0; i < v.cols(); ++i) {
          for (int k = 0; k < 3; ++k) out.mutable_at(i, k) = v(k, i);
        }
        return out;
      }, "(N, 3) visual-mesh vertices in the COM frame")
      .def_property_readonly("triangles", [](const ObjectRef& o) {
        const auto& t = o.ptr->visual.triangles;
        py::array_t<std::int64_t> out({py::ssize_t(t.cols()), py::ssize_t(3)});
        for (Eigen::Index i = 0; i < t.cols(); ++i) {
          for (int k = 0; k < 3; ++k) out.mutable_at(i, k) = t(k, i);
        }
        return out;
      }, "(M, 3) vertex indices of the visual mesh's triangles")
      .def("convert", [](const ObjectRef& ref, const Array& poses, const std::string& from, const std::string& to) {
             const std::size_t n = rows_of(poses, 7, "poses");
             py::array_t<double> out({py::ssize_t(n), py::ssize_t(7)});
             for (std::size_t i = 0; i < n; ++i) {
               put_pose(out.mutable_data(py::ssize_t(i), 0),
                        ref.ptr->convert(pose_of(poses.data(py::ssize_t(i), 0), i), frame_of(from), frame_of(to)));
             }
             return out;
           },
           py::arg("poses"), py::arg("from_frame"), py::arg("to_frame"),
           "convert(poses, from_frame, to_frame) -> (N, 7)\n\n(N, 7) poses from one frame ('mesh': the mesh "
           "file's, 'com') to the other.")
      .def("surface_samples", [](const ObjectRef& ref, std::size_t n, std::uint64_t seed) {
             QDGRASP_THROW_UNLESS(n > 0, "surface_samples: n must be > 0, got 0");
             Rng rng = Rng::stream(seed, "contact-points");
             const geometry::SurfaceSamples s(ref.ptr->visual, n, rng);
             py::array_t<double> points({py::ssize_t(n), py::ssize_t(3)}), normals({py::ssize_t(n), py::ssize_t(3)});
             for (std::size_t i = 0; i < n; ++i) {
               for (int k = 0; k < 3; ++k) {
                 points.mutable_at(py::ssize_t(i), k) = s.point(i)[k];
                 normals.mutable_at(py::ssize_t(i), k) = s.normal(i)[k];
               }
             }
             return py::make_tuple(points, normals);
           },
           py::arg("n"), py::arg("seed") = 0,
           "surface_samples(n, seed=0) -> (points (n, 3), normals (n, 3))\n\nPoints drawn uniformly by area on "
           "the visual mesh, COM frame, with their triangles' outward normals.")
      .def("__repr__", [](const ObjectRef& o) { return "<qdgrasp.Object " + o.ptr->name + ">"; });
  m.def("load_object",
        [](const std::string& spec, const std::string& assets, double mass, double density, double scale) {
          geometry::ObjectLoadOptions options;
          options.mass = mass;
          options.density = density;
          options.scale = geometry::Vector3::Constant(scale);
          return ObjectRef{std::make_shared<const geometry::ObjectModel>(pipeline::resolve_object(spec, assets, options)),
                           spec, mass, density, scale};
        },
        py::arg("spec"), py::arg("assets") = pipeline::default_assets_dir(), py::arg("mass") = 0.0,
        py::arg("density") = 0.0, py::arg("scale") = 1.0,
        "load_object(spec, assets=$QDGRASP_ASSETS, mass=0, density=0, scale=1) -> Object\n\nAn object as "
        "`qdgrasp run --object` takes it: 'builtin:<name>', a name under <assets>/objects, an object URDF, or a "
        "mesh (mass in kg, or density in kg/m^3, default 500 with a warning, and scale for a bare mesh).");

  m.def("methods", [] {
    std::vector<std::string> names;
    for (const auto& meth : pipeline::methods()) names.push_back(meth.name);
    return names;
  }, "methods() -> list[str]\n\nThe method names (the paper's, then qdgrasp's explore methods).");

  bind_grasp_types(m);

  m.def("map_genomes",
        [](const PriorArg& prior, const Array& genomes, const HandRef& hand, const ObjectRef& object, std::uint64_t seed) {
          const auto requests = map_rows(prior, genomes, hand, object, seed);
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
        py::arg("prior"), py::arg("genomes"), py::arg("hand"), py::arg("object"), py::arg("seed") = 0,
        "map_genomes(prior, genomes, hand, object, seed=0) -> dict\n\nGenomes (N, k) in [-1, 1] -> the grasps of "
        "a prior (a method name, whose prior is used, or a Prior): poses (N, 7) in the COM frame, synergy, valid, "
        "and reason (why a genome gives no grasp). `seed` draws the prior's contact points S_c as a run's seed does.");

  py::class_<EvaluatorHandle>(m, "Evaluator",
                              "Close-and-shake physics evaluation of grasps (docs/evaluator.md) for one hand and object.")
      .def(py::init([](const HandRef& hand, const ObjectRef& object, const std::string& physics, const py::object& engine,
                       std::uint64_t seed, int dr_trials) {
             eval::BulletOptions options;
             eval::apply_physics_preset(options, physics);
             options.seed = seed;
             options.domain_randomisation.trials = dr_trials;
             const auto arg = engine.cast<EngineArg>();
             return EvaluatorHandle{hand, object, evaluator_of(arg, hand, object, options, {}), seed,
                                    py::isinstance<py::str>(engine) ? py::object() : engine};
           }),
           py::arg("hand"), py::arg("object"), py::arg("physics") = "default", py::arg("engine") = "bullet",
           py::arg("seed") = 0, py::arg("dr_trials") = 0,
           "Evaluator(hand, object, physics='default', engine='bullet', seed=0, dr_trials=0)\n\nphysics: 'default' "
           "(the paper's protocol) or 'fast'; engine: 'bullet', 'mujoco', 'both', or a CustomEvaluator; seed: of the "
           "prior's S_c and of domain randomisation (dr_trials perturbed trials per success).")
      .def_property_readonly("name", [](const EvaluatorHandle& e) { return e.evaluator->name(); },
                             "the back-end: bullet, mujoco, bullet+mujoco, or a CustomEvaluator's name")
      .def("evaluate", &EvaluatorHandle::evaluate, py::arg("poses"), py::arg("synergies") = std::nullopt,
           py::arg("frame") = "com", py::arg("threads") = 0,
           "evaluate(poses, synergies=None, frame='com', threads=0) -> dict\n\nSimulates (N, 7) hand-base poses "
           "(frame 'com' or 'mesh'); returns a dict of (N,) / (N, k) arrays: status (int8 into STATUS_NAMES), valid, "
           "touched, success, robust, fitness, poses (COM frame), synergy, descriptor, joints_before, joints_after, "
           "steps, dr_score, dr_trials, seconds, and message (a list). The GIL is released while it runs.")
      .def("evaluate_genomes", &EvaluatorHandle::evaluate_genomes, py::arg("prior"), py::arg("genomes"),
           py::arg("threads") = 0,
           "evaluate_genomes(prior, genomes, threads=0) -> dict\n\nMaps (N, k) genomes by a prior (a method name or "
           "a Prior; S_c drawn from the evaluator's seed) and simulates them, as `qdgrasp evaluate --genomes` does; "
           "returns the same dict as evaluate().");
}

}  // namespace qdgrasp::python
