// qdgrasp.Prior and qdgrasp.CustomEvaluator: Python subclasses as C++ priors and evaluators.
#include "trampolines.hpp"

#include <cmath>
#include "qdgrasp/prior/pose_formulas.hpp"
#include <limits>

namespace qdgrasp::python {

namespace {

/// What a Python prior's do_map sees of the scene (valid during the call only).
struct SceneView {
  const prior::PriorScene* scene;
};

class PythonPrior : public prior::Prior {
 public:
  PythonPrior(std::string name, std::size_t genes) : name_(std::move(name)), genes_(genes) {
    QDGRASP_THROW_UNLESS(!name_.empty(), "Prior: name must not be empty");
  }
  [[nodiscard]] std::string name() const override { return name_; }

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return genes_; }
  [[nodiscard]] prior::PriorResult do_map(std::span<const double> genes, const prior::PriorScene& scene,
                                          const gripper::Gripper& gripper) const override {
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const prior::Prior*>(this), "do_map");
    QDGRASP_THROW_UNLESS(bool(f), "Prior '", name_, "': a qdgrasp.Prior subclass must define do_map(genes, scene, hand)");
    // The hand as Python sees it, not owned: it lives as long as the search that calls.
    const HandRef hand{std::shared_ptr<const gripper::Gripper>(std::shared_ptr<void>(), &gripper), ""};
    const py::object r = f(py::array_t<double>(py::ssize_t(genes.size()), genes.data()), SceneView{&scene}, hand);
    if (r.is_none()) return prior::Invalid{name_ + ": no grasp"};
    if (py::isinstance<py::str>(r)) return prior::Invalid{r.cast<std::string>()};
    QDGRASP_THROW_UNLESS(py::isinstance<prior::Grasp>(r), "Prior '", name_,
                         "'.do_map must return a qdgrasp.Grasp, a reason (str) or None, got ",
                         std::string(py::str(r.get_type())));
    return r.cast<prior::Grasp>();
  }

 private:
  std::string name_;
  std::size_t genes_;
};

eval::Status status_of(const py::handle& o) {
  if (py::isinstance<py::str>(o)) {
    const std::string s = o.cast<std::string>();
    for (int k = 0; k <= int(eval::Status::PhysicsFailure); ++k) {
      if (s == eval::to_string(eval::Status(k))) return eval::Status(k);
    }
    throw InvalidArgument("CustomEvaluator.do_evaluate: status '" + s + "' is not one of STATUS_NAMES");
  }
  const int k = o.cast<int>();
  QDGRASP_THROW_UNLESS(k >= 0 && k <= int(eval::Status::PhysicsFailure), "CustomEvaluator.do_evaluate: status ", k,
                       " is not an index into STATUS_NAMES");
  return eval::Status(k);
}

Eigen::VectorXd joints_of(const py::dict& d, const char* key, std::size_t dof) {
  if (!d.contains(key)) return Eigen::VectorXd::Constant(Eigen::Index(dof), std::numeric_limits<double>::quiet_NaN());
  const auto a = py::cast<Array>(d[key]);
  QDGRASP_THROW_UNLESS(std::size_t(a.size()) == dof, "CustomEvaluator.do_evaluate: ", key, " has ", a.size(),
                       " values, the hand ", dof, " joints");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), Eigen::Index(dof));
}

class PythonEvaluator : public eval::Evaluator {
 public:
  PythonEvaluator(std::string name, const HandRef& hand, int shakes)
      : name_(std::move(name)), dof_(hand.ptr->hand.dof()), shakes_(shakes) {
    QDGRASP_THROW_UNLESS(shakes_ >= 0, "CustomEvaluator: shakes must be >= 0, got ", shakes_);
  }
  [[nodiscard]] std::string name() const override { return name_; }

 protected:
  [[nodiscard]] eval::EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const override {
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const eval::Evaluator*>(this), "do_evaluate");
    QDGRASP_THROW_UNLESS(bool(f), "CustomEvaluator '", name_, "': a subclass must define do_evaluate(grasp, id)");
    const py::object r = f(grasp, id);
    QDGRASP_THROW_UNLESS(py::isinstance<py::dict>(r), "CustomEvaluator '", name_,
                         "'.do_evaluate must return a dict (status, success, fitness, ...), got ",
                         std::string(py::str(r.get_type())));
    const py::dict d = r.cast<py::dict>();
    for (const auto& [key, value] : d) {
      static const std::vector<std::string> known{"status", "success", "touched", "fitness", "joints_before",
                                                  "joints_after", "steps", "message"};
      const std::string k = py::str(key);
      QDGRASP_THROW_UNLESS(std::find(known.begin(), known.end(), k) != known.end(), "CustomEvaluator '", name_,
                           "'.do_evaluate: unknown key '", k, "' (known: status, success, touched, fitness, "
                           "joints_before, joints_after, steps, message)");
    }
    eval::EvaluationResult out;
    out.status = d.contains("status") ? status_of(d["status"]) : eval::Status::NoContact;
    out.success = d.contains("success") ? d["success"].cast<bool>() : out.status == eval::Status::Grasped;
    out.touched = d.contains("touched") ? d["touched"].cast<bool>() : out.success;
    out.fitness = d.contains("fitness") ? d["fitness"].cast<int>() : 0;
    QDGRASP_THROW_UNLESS(out.fitness >= 0 && out.fitness <= shakes_, "CustomEvaluator '", name_, "': fitness ",
                         out.fitness, " outside [0, shakes = ", shakes_, "]");
    // Shake records as the Bullet evaluator fills them: survived = within the fitness.
    for (int k = 0; k < shakes_; ++k) {
      eval::ShakeResult s;
      s.name = "shake_" + std::to_string(k);
      s.survived = out.success && k < out.fitness;
      out.shakes.push_back(s);
    }
    out.joints_before = joints_of(d, "joints_before", dof_);
    out.joints_after = joints_of(d, "joints_after", dof_);
    out.steps = d.contains("steps") ? d["steps"].cast<int>() : 0;
    if (d.contains("message")) out.message = d["message"].cast<std::string>();
    // The behaviour descriptor: the commanded base position in the COM frame (protocol 8.4).
    out.descriptor = grasp.base_pose.translation();
    out.base_pose = grasp.base_pose;
    out.synergy = grasp.synergy;
    return out;
  }

 private:
  std::string name_;
  std::size_t dof_;
  int shakes_;
};

}  // namespace

std::shared_ptr<const eval::Evaluator> evaluator_of(const EngineArg& engine, const HandRef& hand,
                                                    const ObjectRef& object, const eval::BulletOptions& options,
                                                    const eval::MujocoSettings& mujoco) {
  if (const auto* name = std::get_if<std::string>(&engine)) {
    return eval::make_evaluator(*name, hand.ptr, object.ptr, options, mujoco);
  }
  const auto& e = std::get<std::shared_ptr<eval::Evaluator>>(engine);
  QDGRASP_THROW_UNLESS(e != nullptr, "engine: None");
  return e;
}

void bind_grasp_types(py::module_& m) {
  py::class_<prior::Grasp>(m, "Grasp",
                           "A grasp: the hand base's pose in the object's COM frame and how the hand closes, with the "
                           "prior's diagnostics (NaN where unused).")
      .def(py::init([](const std::optional<Array>& pose, int synergy) {
             prior::Grasp g;
             if (pose) {
               QDGRASP_THROW_UNLESS(pose->size() == 7, "Grasp: pose needs 7 values (x, y, z, qx, qy, qz, qw), got ",
                                    pose->size());
               g.base_pose = pose_of(pose->data(), 0);
             }
             g.synergy = synergy;
             return g;
           }),
           py::arg("pose") = std::nullopt, py::arg("synergy") = 0,
           "Grasp(pose=None, synergy=0): pose (7,) x, y, z, qx, qy, qz, qw in the COM frame")
      .def_property("pose", [](const prior::Grasp& g) { return pose_array(g.base_pose); },
                    [](prior::Grasp& g, const Array& p) {
                      QDGRASP_THROW_UNLESS(p.size() == 7, "Grasp.pose: 7 values, got ", p.size());
                      g.base_pose = pose_of(p.data(), 0);
                    }, "(7,) x, y, z, qx, qy, qz, qw of the hand base, COM frame")
      .def_property("matrix", [](const prior::Grasp& g) {
        py::array_t<double> out({py::ssize_t(4), py::ssize_t(4)});
        const Eigen::Matrix4d t = g.base_pose.matrix();
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) out.mutable_at(r, c) = t(r, c);
        }
        return out;
      }, [](prior::Grasp& g, const Array& t) {
        QDGRASP_THROW_UNLESS(t.ndim() == 2 && t.shape(0) == 4 && t.shape(1) == 4, "Grasp.matrix: a (4, 4) array");
        Eigen::Matrix4d mat;
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) mat(r, c) = t.at(r, c);
        }
        const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
        QDGRASP_THROW_UNLESS((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                                 rot.determinant() > 0,
                             "Grasp.matrix: the rotation block is not orthonormal");
        g.base_pose.linear() = rot;
        g.base_pose.translation() = mat.topRightCorner<3, 1>();
      }, "(4, 4) homogeneous transform of the hand base, COM frame")
      .def_readwrite("synergy", &prior::Grasp::synergy, "index into the hand's synergies")
      .def_property("contact", [](const prior::Grasp& g) { return array3(g.contact); },
                    [](prior::Grasp& g, const py::object& v) { g.contact = vector3(v, "Grasp.contact"); },
                    "the target contact point c (COM frame)")
      .def_property("normal", [](const prior::Grasp& g) { return array3(g.normal); },
                    [](prior::Grasp& g, const py::object& v) { g.normal = vector3(v, "Grasp.normal"); },
                    "the surface normal at c")
      .def_readwrite("nu", &prior::Grasp::nu, "approach angle to the normal, rad")
      .def_readwrite("d", &prior::Grasp::d, "standoff, m")
      .def_readwrite("xi", &prior::Grasp::xi, "azimuth about the normal, rad")
      .def_readwrite("omega", &prior::Grasp::omega, "roll about the approach axis, rad")
      .def("__repr__", [](const prior::Grasp& g) {
        const auto& p = g.base_pose.translation();
        return "<qdgrasp.Grasp at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
               std::to_string(p.z()) + "), synergy " + std::to_string(g.synergy) + ">";
      });

  m.def("contact_pose",
        [](const py::object& contact, const py::object& normal, double nu, double d, double xi, double omega,
           const HandRef& hand) {
          const auto& desc = hand.ptr->description;
          return pose_array(prior::contact_pose(vector3(contact, "contact"), vector3(normal, "normal"), nu,
                                                d + desc.wrist_palm_offset, xi, omega, desc.post_rotation,
                                                desc.roll_axis));
        },
        py::arg("contact"), py::arg("normal"), py::arg("nu"), py::arg("d"), py::arg("xi"), py::arg("omega"),
        py::arg("hand"),
        "contact_pose(contact, normal, nu, d, xi, omega, hand) -> (7,)\n\nThe contact / approach priors' pose "
        "(protocol 6.2-6.3): the hand approaching the contact point at angle nu to the normal, azimuth xi, palm d "
        "from the point (plus the hand's wrist-palm offset), rolled by omega; COM frame. For priors written in "
        "Python.");

  py::class_<SceneView>(m, "PriorScene",
                        "The object side of a prior (valid during do_map only): the contact-point set S_c and the "
                        "finder box, COM frame.")
      .def_property_readonly("finder_box", [](const SceneView& s) {
        return py::make_tuple(array3(s.scene->finder_box().min), array3(s.scene->finder_box().max));
      }, "(lower (3,), upper (3,)) of the contact-point-finder box (protocol 6.1)")
      .def_property_readonly("contact_count", [](const SceneView& s) { return s.scene->contacts().size(); },
                             "the number of points of S_c")
      .def("nearest_contact", [](const SceneView& s, const py::object& point) {
             return s.scene->contacts().nearest(vector3(point, "nearest_contact"));
           }, py::arg("point"), "nearest_contact(point) -> int: the index of S_c's point nearest to `point` (3,)")
      .def("contact", [](const SceneView& s, std::size_t i) {
             QDGRASP_THROW_UNLESS(i < s.scene->contacts().size(), "contact: index ", i, " >= ", s.scene->contacts().size());
             return py::make_tuple(array3(s.scene->contacts().point(i)), array3(s.scene->contacts().normal(i)));
           }, py::arg("i"), "contact(i) -> (point (3,), normal (3,))");

  py::class_<prior::Prior, PythonPrior, std::shared_ptr<prior::Prior>>(
      m, "Prior",
      "A genome -> grasp mapping. Built-in priors come from make_prior(); a Python prior subclasses this class:\n\n"
      "    class TopDown(qdgrasp.Prior):\n"
      "        def __init__(self):\n"
      "            super().__init__('top_down', genes=5)\n"
      "        def do_map(self, genes, scene, hand):   # genes: (5,) in [-1, 1]\n"
      "            ...; return qdgrasp.Grasp(pose) # or a reason (str) / None: no grasp\n\n"
      "The hand's closing genes follow the prior's own; map() checks and clips the genome and sets the synergy. "
      "The search calls do_map holding the GIL (one call at a time).")
      .def(py::init<std::string, std::size_t>(), py::arg("name"), py::arg("genes"))
      .def_property_readonly("name", &prior::Prior::name, "the prior's name (a run's summary.json records it)")
      .def_property_readonly("genes", &prior::Prior::method_genes, "the genes the prior reads itself")
      .def("genome_size", [](const prior::Prior& p, const HandRef& h) { return p.genome_size(*h.ptr); }, py::arg("hand"),
           "genes + the hand's closing genes")
      .def("__repr__", [](const prior::Prior& p) { return "<qdgrasp.Prior " + p.name() + ">"; });
  m.def("make_prior", [](const std::string& method, const HandRef& hand) {
          return std::const_pointer_cast<prior::Prior>(prior_of(PriorArg(method), *hand.ptr));
        },
        py::arg("method"), py::arg("hand"),
        "make_prior(method, hand) -> Prior\n\nThe built-in prior of a method name (contact, approach, antipodal, raw, "
        "mixture) for a hand.");

  py::class_<eval::Evaluator, PythonEvaluator, std::shared_ptr<eval::Evaluator>>(
      m, "CustomEvaluator",
      "An evaluator written in Python, for Evaluator(engine=...) and run(engine=...):\n\n"
      "    class Mine(qdgrasp.CustomEvaluator):\n"
      "        def __init__(self, hand):\n"
      "            super().__init__('mine', hand, shakes=2)\n"
      "        def do_evaluate(self, grasp, id):           # grasp: qdgrasp.Grasp (COM frame)\n"
      "            return {'status': 'grasped', 'fitness': 2}\n\n"
      "do_evaluate returns a dict with any of: status (a STATUS_NAMES name or index; default 'no_contact'), "
      "success (default status == 'grasped'), touched (default success), fitness (0..shakes), joints_before, "
      "joints_after (hand.dof values; default NaN), steps, message. The descriptor is the grasp's position. Calls "
      "hold the GIL: a Python evaluator runs one evaluation at a time.")
      .def(py::init<std::string, const HandRef&, int>(), py::arg("name"), py::arg("hand"), py::arg("shakes") = 2)
      .def_property_readonly("name", &eval::Evaluator::name, "the name given to the constructor (the engine name "
                             "under grasps/qualities/ in grasps.h5)");
}

}  // namespace qdgrasp::python
