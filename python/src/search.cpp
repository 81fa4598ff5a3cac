// qdgrasp.run (io::run_search: the same search and run folder as `qdgrasp run`), reading run and
// dataset files into arrays, and coverage of a reference set.
#include <csignal>

#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/run_folder.hpp"
#include "trampolines.hpp"

namespace qdgrasp::python {

namespace {

py::dict stats_dict(const pipeline::IterationStats& s, const std::optional<io::Coverage>& cvg) {
  py::dict d;
  d["generation"] = s.generation;
  d["evaluations"] = s.evaluations;
  d["evaluations_all"] = s.evaluations_all;
  d["evaluations_reused"] = s.evaluations_reused;
  d["wall_seconds"] = s.wall_seconds;
  d["cpu_seconds"] = s.cpu_seconds;
  d["evaluation_seconds"] = s.evaluation_seconds;
  d["archive_size"] = s.archive_size;
  d["dataset_size"] = s.dataset_size;
  d["successes"] = s.successes;
  d["robust"] = s.robust;
  d["success_cells"] = s.success_cells;
  d["robust_cells"] = s.robust_cells;
  d["success_poses"] = s.success_poses;
  d["outcome_cells"] = s.outcome_cells;
  d["qd_score"] = s.qd_score;
  d["coverage"] = cvg ? py::cast(cvg->cvg()) : py::none();
  d["robust_coverage"] = cvg ? py::cast(cvg->robust_cvg()) : py::none();
  return d;
}

/// The dataset of a run as arrays: the outcome arrays of evaluate() plus id, generation,
/// genome, and transforms (N, 4, 4) of the hand base in the mesh-file frame (as grasps.h5 has
/// them before its gripper-frame rotation: hand base, not the exported gripper frame).
py::dict dataset_arrays(const std::vector<pipeline::GraspRecord>& records, const gripper::Gripper& hand,
                        const geometry::ObjectModel& object, std::size_t genes) {
  std::vector<eval::EvaluationResult> results;
  std::vector<prior::Grasp> grasps;
  results.reserve(records.size());
  grasps.reserve(records.size());
  for (const auto& r : records) {
    results.push_back(r.result);
    grasps.push_back(r.grasp);
    grasps.back().base_pose = r.result.base_pose;
  }
  py::dict out = outcome_arrays(results, grasps, hand.hand.dof());
  const auto n = py::ssize_t(records.size());
  py::array_t<std::int64_t> id(n), generation(n);
  py::array_t<double> genome({n, py::ssize_t(genes)}), transforms({n, py::ssize_t(4), py::ssize_t(4)});
  py::array_t<double> mesh_poses({n, py::ssize_t(7)});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& r = records[std::size_t(i)];
    id.mutable_at(i) = std::int64_t(r.id);
    generation.mutable_at(i) = std::int64_t(r.generation);
    for (py::ssize_t g = 0; g < py::ssize_t(genes); ++g) {
      genome.mutable_at(i, g) = g < r.genome.size() ? r.genome[g] : std::nan("");
    }
    const geometry::Isometry3 mesh = object.convert(r.result.base_pose, geometry::Frame::Com, geometry::Frame::Mesh);
    put_pose(mesh_poses.mutable_data(i, 0), mesh);
    const Eigen::Matrix4d t = mesh.matrix();
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) transforms.mutable_at(i, a, b) = t(a, b);
    }
  }
  out["id"] = id;
  out["generation"] = generation;
  out["genome"] = genome;
  out["mesh_poses"] = mesh_poses;
  out["transforms"] = transforms;
  return out;
}

py::object hdf5_array(const io::Hdf5Array& a) {
  std::vector<py::ssize_t> shape(a.dims.begin(), a.dims.end());
  switch (a.kind) {
    case io::Hdf5Array::Kind::Float: {
      py::array_t<double> out(shape);
      std::copy(a.floats.begin(), a.floats.end(), out.mutable_data());
      return std::move(out);
    }
    case io::Hdf5Array::Kind::Integer: {
      py::array_t<std::int64_t> out(shape);
      std::copy(a.integers.begin(), a.integers.end(), out.mutable_data());
      return std::move(out);
    }
    case io::Hdf5Array::Kind::String:
      if (a.dims.empty()) return py::str(a.strings.empty() ? std::string() : a.strings[0]);
      return py::cast(a.strings);
  }
  return py::none();
}

/// A successful-position set from a path (a run folder's grasps.csv, or a reference CSV) or an
/// (N, 4) array x, y, z, fitness.
io::ReferenceSet positions_of(const py::object& o, geometry::Frame frame, const char* what, bool run) {
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(o));
    if (run && std::filesystem::is_directory(path)) return io::successful_positions(path, frame);
    return io::read_reference(path);
  }
  const auto a = py::cast<Array>(o);
  QDGRASP_THROW_UNLESS(a.ndim() == 2 && a.shape(1) == 4, what, ": a path, or an (N, 4) array of x, y, z, fitness");
  io::ReferenceSet set;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    set.add(io::position_key(a.at(i, 0), a.at(i, 1), a.at(i, 2)), int(std::lround(a.at(i, 3))));
  }
  return set;
}

}  // namespace

void bind_search(py::module_& m) {
  m.def("_run",
        [](const std::string& config_file, const std::string& overrides, const std::optional<HandRef>& hand,
           const std::optional<ObjectRef>& object, const std::string& out, const std::optional<PriorArg>& prior,
           const std::optional<EngineArg>& engine, const py::object& on_generation, bool keep_dataset) {
          io::RunConfig base;
          base.search.threads = 0;  // all cores unless told otherwise, as `qdgrasp run` (results do not depend on it)
          if (!config_file.empty()) base = io::load_run_config(config_file, base);
          const io::RunConfig rc = io::parse_run_config(overrides, "qdgrasp.run keyword arguments", base);
          rc.validate();
          io::RunPlugins plugins;
          if (hand) plugins.hand = hand->ptr;
          if (object) plugins.object = object->ptr;
          if (prior) {
            const auto h = plugins.hand ? plugins.hand
                                        : std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(rc.hand, rc.assets));
            plugins.hand = h;
            plugins.prior = prior_of(*prior, *h);
          }
          if (engine && std::holds_alternative<std::shared_ptr<eval::Evaluator>>(*engine)) {
            plugins.evaluator = std::get<std::shared_ptr<eval::Evaluator>>(*engine);
            QDGRASP_THROW_UNLESS(plugins.evaluator != nullptr, "engine: None");
          }
          std::atomic<bool> interrupt{false};
          io::RunFolderOptions options;
          options.keep_dataset = keep_dataset;
          options.stop = &interrupt;
          options.log = [](const std::string& line) {
            const py::gil_scoped_acquire gil;
            py::module_::import("sys").attr("stderr").attr("write")("qdgrasp: " + line + "\n");
          };
          options.on_generation = [&](const io::GenerationReport& g) {
            const py::gil_scoped_acquire gil;
            // Ctrl-C while the search runs without the GIL: end after this generation, whose files
            // are complete, then raise KeyboardInterrupt.
            if (PyErr_CheckSignals() != 0) {
              PyErr_Clear();
              interrupt.store(true);
              return false;
            }
            if (on_generation.is_none()) return true;
            const py::object r = on_generation(stats_dict(g.stats, g.coverage));
            return r.is_none() || r.cast<bool>();
          };
          io::RunResult result;
          {
            const py::gil_scoped_release free;
            result = io::run_search(rc, out, options, plugins);
          }
          if (interrupt.load()) {
            PyErr_SetNone(PyExc_KeyboardInterrupt);
            throw py::error_already_set();
          }
          py::dict d;
          d["grasps"] = dataset_arrays(result.dataset, *result.hand, *result.object, result.genome_size);
          d["stats"] = stats_dict(result.last, result.coverage);
          d["interrupted"] = result.interrupted;
          d["dir"] = out.empty() ? py::object(py::none()) : py::object(py::str(out));
          d["joint_names"] = joint_names(*result.hand);
          d["config"] = io::run_config_yaml(rc);
          return d;
        },
        py::arg("config_file"), py::arg("overrides"), py::arg("hand"), py::arg("object"), py::arg("out"),
        py::arg("prior"), py::arg("engine"), py::arg("on_generation"), py::arg("keep_dataset"),
        "the search behind qdgrasp.run (see its docstring)");

  m.def("read_grasps",
        [](const std::filesystem::path& file) {
          io::Hdf5Contents contents;
          {
            const py::gil_scoped_release free;
            contents = io::read_hdf5(file);
          }
          py::dict out;
          for (const auto& a : contents.arrays) out[py::str(a.path)] = hdf5_array(a);
          py::dict attrs;
          for (const auto& [k, v] : contents.attributes) attrs[py::str(k)] = v;
          out["attrs"] = attrs;
          return out;
        },
        py::arg("file"),
        "read_grasps(file) -> dict\n\nEvery dataset of an ACRONYM grasp file (a run's grasps.h5 or a dataset's "
        "grasps/<object>__<hand>.h5) by path ('grasps/transforms' (N, 4, 4), 'grasps/qualities/bullet/fitness', "
        "'grasps/qualities/flex/object_in_gripper', 'grasps/configurations', 'grasps/qd/genome', ...; formats.md), "
        "numbers as numpy arrays, strings as str or lists, and the root attributes under 'attrs'.");

  m.def("coverage",
        [](const py::object& run, const py::object& reference, const std::string& frame, int max_fitness) {
          const geometry::Frame f = frame_of(frame);
          const io::Coverage c = io::coverage(positions_of(run, f, "run", true),
                                              positions_of(reference, f, "reference", false), max_fitness);
          py::dict out;
          out["reference_size"] = c.reference_size;
          out["covered"] = c.covered;
          out["cvg"] = c.cvg();
          out["reference_robust"] = c.reference_robust;
          out["covered_robust"] = c.covered_robust;
          out["robust_cvg"] = c.robust_cvg();
          return out;
        },
        py::arg("run"), py::arg("reference"), py::arg("frame") = "mesh", py::arg("max_fitness") = 2,
        "coverage(run, reference, frame='mesh', max_fitness=2) -> dict\n\ncvg(G) of a reference set S_G (protocol "
        "11): `run` is a run folder (its successful grasps, positions in `frame`: 'mesh', or 'com' for the seed's "
        "published sets) or an (N, 4) array x, y, z, fitness of successful positions; `reference` a reference CSV "
        "(x,y,z,fitness) or such an array. Returns reference_size, covered, cvg, and the robust counterparts "
        "(positions whose best fitness is max_fitness).");
}

}  // namespace qdgrasp::python
