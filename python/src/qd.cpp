// qdgrasp.qd: the QD core on its own (archives, emitters, schedulers), for problems that are not
// grasps, with the CMA-MAE paper's benchmark domains. Solutions and descriptors are (N, d) numpy
// rows; the C++ core keeps one per column, which is the same memory.
#include <limits>

#include "common.hpp"
#include "qdgrasp/qd.hpp"
#include "qdgrasp/qd/domains/linear_projection.hpp"

namespace qdgrasp::python {

namespace {

using Archive = qd::GridArchive<>;

qd::Vector vector_of(const Array& a, const char* what) {
  QDGRASP_THROW_UNLESS(a.ndim() == 1, what, ": a 1-D array, got ", a.ndim(), " dimensions");
  return Eigen::Map<const qd::Vector>(a.data(), a.shape(0));
}

/// (N, d) rows as the core's d x N columns.
qd::Matrix columns_of(const Array& a, Eigen::Index d, const char* what) {
  QDGRASP_THROW_UNLESS(a.ndim() == 2 && a.shape(1) == d, what, ": an (N, ", d, ") array, got ",
                       a.ndim() == 2 ? "width " + std::to_string(a.shape(1)) : std::to_string(a.ndim()) + " dimensions");
  return Eigen::Map<const qd::Matrix>(a.data(), d, a.shape(0));
}

py::array_t<double> rows_of_matrix(const qd::Matrix& m) {
  py::array_t<double> out({py::ssize_t(m.cols()), py::ssize_t(m.rows())});
  std::copy(m.data(), m.data() + m.size(), out.mutable_data());
  return out;
}

py::array_t<double> array_of(const qd::Vector& v) { return py::array_t<double>(py::ssize_t(v.size()), v.data()); }

qd::Bounds bounds_of(const std::optional<Array>& lower, const std::optional<Array>& upper) {
  QDGRASP_THROW_UNLESS(bool(lower) == bool(upper), "bounds: give both lower and upper, or neither");
  if (!lower) return {};
  return {vector_of(*lower, "lower"), vector_of(*upper, "upper")};
}

py::dict archive_data(const Archive& a) {
  const auto n = py::ssize_t(a.size());
  py::array_t<double> solutions({n, py::ssize_t(a.solution_dim())}), descriptors({n, py::ssize_t(a.descriptor_dim())});
  py::array_t<double> objectives(n), thresholds(n);
  py::array_t<std::int64_t> cells(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto e = a.elite(std::size_t(i));
    for (Eigen::Index k = 0; k < e.solution.size(); ++k) solutions.mutable_at(i, k) = e.solution[k];
    for (Eigen::Index k = 0; k < e.descriptor.size(); ++k) descriptors.mutable_at(i, k) = e.descriptor[k];
    objectives.mutable_at(i) = e.objective;
    thresholds.mutable_at(i) = e.threshold;
    cells.mutable_at(i) = std::int64_t(e.cell);
  }
  py::dict d;
  d["solutions"] = solutions;
  d["objectives"] = objectives;
  d["descriptors"] = descriptors;
  d["cells"] = cells;
  d["thresholds"] = thresholds;
  return d;
}

py::tuple add_results(const qd::AddResults& r) {
  py::array_t<std::int8_t> status(py::ssize_t(r.size()));
  for (std::size_t i = 0; i < r.size(); ++i) status.mutable_at(py::ssize_t(i)) = std::int8_t(r.statuses[i]);
  return py::make_tuple(status, array_of(r.values));
}

/// Every scheduler behind one Python class: ask, tell and the archives.
class AnyScheduler {
 public:
  virtual ~AnyScheduler() = default;
  virtual const qd::Matrix& ask() = 0;
  virtual void tell(const qd::Vector& objectives, const qd::Matrix& descriptors) = 0;
  virtual Archive& archive() = 0;
  virtual Archive* result_archive() = 0;
  virtual std::size_t batch_size() const = 0;
  virtual std::size_t iterations() const = 0;
  virtual const qd::AddResults& last_add_results() const = 0;
};

template <typename S>
class SchedulerOf final : public AnyScheduler {
 public:
  explicit SchedulerOf(S s) : s_(std::move(s)) {}
  const qd::Matrix& ask() override { return s_.ask(); }
  void tell(const qd::Vector& objectives, const qd::Matrix& descriptors) override {
    s_.tell(objectives, descriptors, std::span<const qd::NoPayload>{});
  }
  Archive& archive() override { return s_.archive(); }
  Archive* result_archive() override {
    // The scheduler's own result archive (a const accessor only: it is filled by tell()).
    return s_.has_result_archive() ? const_cast<Archive*>(&*s_.result_archive()) : nullptr;
  }
  std::size_t batch_size() const override { return s_.batch_size(); }
  std::size_t iterations() const override { return s_.iterations(); }
  const qd::AddResults& last_add_results() const override { return s_.last_add_results(); }

 private:
  S s_;
};

template <typename S>
std::shared_ptr<AnyScheduler> erase(S s) {
  return std::make_shared<SchedulerOf<S>>(std::move(s));
}

std::optional<Archive> result_of(const std::optional<Archive>& result) { return result; }

qd::Ranker ranker_of(const std::string& name) {
  if (name == "imp") return qd::Ranker::Improvement;
  if (name == "2imp") return qd::Ranker::TwoStageImprovement;
  throw InvalidArgument("ranker: 'imp' or '2imp', got '" + name + "'");
}

qd::ParentSelection selection_of(const std::string& name) {
  if (name == "mu") return qd::ParentSelection::Mu;
  if (name == "filter") return qd::ParentSelection::Filter;
  throw InvalidArgument("selection: 'mu' or 'filter', got '" + name + "'");
}

qd::RestartRule restart_of(const std::string& name) {
  if (name == "basic") return qd::RestartRule::basic();
  if (name == "no_improvement") return qd::RestartRule::no_improvement();
  throw InvalidArgument("restart: 'basic' or 'no_improvement', got '" + name + "'");
}

}  // namespace

void bind_qd(py::module_& root) {
  py::module_ m = root.def_submodule(
      "qd", "The QD core on its own: grid archives (MAP-Elites and CMA-MAE semantics of pyribs, docs/qd-core.md), "
            "schedulers (map_elites, cma_mae, cma_me, random_sampling) with ask() / tell(), and the CMA-MAE paper's "
            "benchmark domains. Solutions and descriptors are (N, d) arrays, one per row.");
  m.attr("STATUS_NAMES") = std::vector<std::string>{"not_added", "improve_existing", "new"};

  py::class_<Archive>(m, "GridArchive", "An elite archive over a grid of cells (one elite per cell).")
      .def(py::init([](const std::vector<std::size_t>& dims, const Array& lower, const Array& upper,
                       Eigen::Index solution_dim, std::optional<double> learning_rate, double threshold_min,
                       double qd_score_offset) {
             qd::ArchiveOptions o;
             o.learning_rate = learning_rate;
             o.threshold_min = threshold_min;
             o.qd_score_offset = qd_score_offset;
             o.validate();
             return Archive(qd::GridCells(dims, vector_of(lower, "lower"), vector_of(upper, "upper")), solution_dim, o);
           }),
           py::arg("dims"), py::arg("lower"), py::arg("upper"), py::arg("solution_dim"),
           py::arg("learning_rate") = std::nullopt, py::arg("threshold_min") = -std::numeric_limits<double>::infinity(),
           py::arg("qd_score_offset") = 0.0,
           "GridArchive(dims, lower, upper, solution_dim, learning_rate=None, threshold_min=-inf, qd_score_offset=0)"
           "\n\ndims: cells per descriptor axis; lower, upper: the descriptor box. Defaults give MAP-Elites; CMA-MAE "
           "sets learning_rate < 1 and a finite threshold_min.")
      .def("add", [](Archive& a, const Array& solutions, const Array& objectives, const Array& descriptors) {
             const qd::Matrix x = columns_of(solutions, a.solution_dim(), "solutions");
             const qd::Matrix m = columns_of(descriptors, a.descriptor_dim(), "descriptors");
             return add_results(a.add_batch(x, vector_of(objectives, "objectives"), m));
           },
           py::arg("solutions"), py::arg("objectives"), py::arg("descriptors"),
           "add(solutions (N, d), objectives (N,), descriptors (N, m)) -> (status int8 (N,), value (N,))\n\n"
           "Batch insertion (qd-reference 2.1); status indexes qd.STATUS_NAMES, value is f - threshold.")
      .def("index_of", [](const Archive& a, const Array& descriptor) { return a.index_of(vector_of(descriptor, "descriptor")); },
           py::arg("descriptor"), "the cell of a descriptor (m,)")
      .def("data", &archive_data,
           "data() -> dict: solutions (n, d), objectives, descriptors (n, m), cells, thresholds of the n elites "
           "(insertion order)")
      .def("clear", &Archive::clear)
      .def_property_readonly("size", &Archive::size, "elites")
      .def_property_readonly("cells", &Archive::cells, "cells of the grid (the product of dims)")
      .def_property_readonly("solution_dim", &Archive::solution_dim, "genes per solution")
      .def_property_readonly("descriptor_dim", &Archive::descriptor_dim, "descriptor axes")
      .def_property_readonly("coverage", &Archive::coverage, "filled cells / cells")
      .def_property_readonly("qd_score", &Archive::qd_score, "sum over elites of objective - qd_score_offset")
      .def_property_readonly("normalized_qd_score", &Archive::normalized_qd_score, "QD score / cells")
      .def_property_readonly("best", [](const Archive& a) -> py::object {
        if (!a.best()) return py::none();
        py::dict d;
        d["solution"] = array_of(a.best()->solution);
        d["descriptor"] = array_of(a.best()->descriptor);
        d["objective"] = a.best()->objective;
        d["cell"] = a.best()->cell;
        return std::move(d);
      }, "the best elite ever inserted (dict), or None")
      .def("__len__", &Archive::size);

  py::class_<AnyScheduler, std::shared_ptr<AnyScheduler>>(
      m, "Scheduler",
      "Emitters over an archive (pyribs' Scheduler): ask() the next solutions, evaluate them, tell() the results. "
      "It holds its own copies of the archives it was made with: read them from .archive and .result_archive.")
      .def("ask", [](AnyScheduler& s) { return rows_of_matrix(s.ask()); },
           "ask() -> (N, d): the next solutions, one per row (emitter order)")
      .def("tell", [](AnyScheduler& s, const Array& objectives, const Array& descriptors) {
             s.tell(vector_of(objectives, "objectives"), columns_of(descriptors, s.archive().descriptor_dim(), "descriptors"));
             return add_results(s.last_add_results());
           },
           py::arg("objectives"), py::arg("descriptors"),
           "tell(objectives (N,), descriptors (N, m)) -> (status, value): the evaluation of the last ask()")
      .def_property_readonly("archive", &AnyScheduler::archive, py::return_value_policy::reference_internal,
                             "the archive the emitters draw from (the scheduler's own copy)")
      .def_property_readonly("result_archive", &AnyScheduler::result_archive, py::return_value_policy::reference_internal,
                             "the passive archive of every evaluated solution, or None")
      .def_property_readonly("batch_size", &AnyScheduler::batch_size, "solutions per ask()")
      .def_property_readonly("iterations", &AnyScheduler::iterations, "tells so far");

  m.def("map_elites",
        [](const Archive& archive, const Array& x0, std::size_t batch_size, const std::string& variation, double sigma,
           double per_gene_probability, double iso_sigma, double line_sigma, const std::optional<Array>& lower,
           const std::optional<Array>& upper, std::uint64_t seed, const std::optional<Archive>& result,
           std::size_t emitters) {
          const qd::Bounds bounds = bounds_of(lower, upper);
          if (variation == "gaussian") {
            const qd::GaussianMutation v{sigma, per_gene_probability, bounds};
            return erase(qd::make_map_elites(archive, qd::UniformSelector{}, v, vector_of(x0, "x0"), batch_size, seed,
                                             result_of(result), emitters));
          }
          QDGRASP_THROW_UNLESS(variation == "iso_line", "variation: 'gaussian' or 'iso_line', got '", variation, "'");
          const qd::IsoLineVariation v{iso_sigma, line_sigma, bounds};
          return erase(qd::make_map_elites(archive, qd::UniformSelector{}, v, vector_of(x0, "x0"), batch_size, seed,
                                           result_of(result), emitters));
        },
        py::arg("archive"), py::arg("x0"), py::arg("batch_size"), py::arg("variation") = "gaussian",
        py::arg("sigma") = 0.1, py::arg("per_gene_probability") = 1.0, py::arg("iso_sigma") = 0.01,
        py::arg("line_sigma") = 0.2, py::arg("lower") = std::nullopt, py::arg("upper") = std::nullopt,
        py::arg("seed") = 0, py::arg("result_archive") = std::nullopt, py::arg("emitters") = 1,
        "map_elites(archive, x0, batch_size, variation='gaussian', sigma=0.1, per_gene_probability=1.0, "
        "iso_sigma=0.01, line_sigma=0.2, lower=None, upper=None, seed=0, result_archive=None, emitters=1) -> "
        "Scheduler\n\nMAP-Elites: parents drawn uniformly from the archive, Gaussian mutation or iso+line variation, "
        "children clipped to [lower, upper]; the first batch mutates x0.");
  const auto cma = [](bool mae) {
    return [mae](const Archive& archive, const Array& x0, std::size_t emitters, double sigma0, std::size_t batch_size,
                 const std::string& ranker, const std::string& selection, const std::string& restart,
                 const std::optional<Array>& lower, const std::optional<Array>& upper, std::uint64_t seed,
                 const std::optional<Archive>& result) {
      qd::CmaEsEmitterOptions o;
      o.cma.sigma0 = sigma0;
      o.cma.batch_size = batch_size;
      o.cma.bounds = bounds_of(lower, upper);
      o.ranker = ranker_of(ranker);
      o.selection = selection_of(selection);
      o.restart = restart_of(restart);
      if (mae) return erase(qd::make_cma_mae(archive, vector_of(x0, "x0"), emitters, o, seed, result_of(result)));
      return erase(qd::make_cma_me(archive, vector_of(x0, "x0"), emitters, o, seed, result_of(result)));
    };
  };
  m.def("cma_mae", cma(true), py::arg("archive"), py::arg("x0"), py::arg("emitters") = 15, py::arg("sigma0") = 0.5,
        py::arg("batch_size") = 36, py::arg("ranker") = "imp", py::arg("selection") = "mu", py::arg("restart") = "basic",
        py::arg("lower") = std::nullopt, py::arg("upper") = std::nullopt, py::arg("seed") = 0,
        py::arg("result_archive") = std::nullopt,
        "cma_mae(archive, x0, emitters=15, sigma0=0.5, batch_size=36, ranker='imp', selection='mu', restart='basic', "
        "lower=None, upper=None, seed=0, result_archive=None) -> Scheduler\n\nCMA-MAE (Fontaine & Nikolaidis 2023): "
        "the archive needs learning_rate < 1 and a finite threshold_min.");
  m.def("cma_me", cma(false), py::arg("archive"), py::arg("x0"), py::arg("emitters") = 15, py::arg("sigma0") = 0.5,
        py::arg("batch_size") = 36, py::arg("ranker") = "2imp", py::arg("selection") = "mu",
        py::arg("restart") = "basic", py::arg("lower") = std::nullopt, py::arg("upper") = std::nullopt,
        py::arg("seed") = 0, py::arg("result_archive") = std::nullopt,
        "cma_me(archive, x0, emitters=15, sigma0=0.5, batch_size=36, ranker='2imp', ...) -> Scheduler\n\nCMA-ME "
        "(Fontaine et al. 2020) over a plain archive.");
  m.def("random_sampling",
        [](const Archive& archive, const Array& lower, const Array& upper, std::size_t batch_size, std::uint64_t seed,
           const std::optional<Archive>& result) {
          return erase(qd::make_random_sampling(archive, bounds_of(lower, upper), batch_size, seed, result_of(result)));
        },
        py::arg("archive"), py::arg("lower"), py::arg("upper"), py::arg("batch_size"), py::arg("seed") = 0,
        py::arg("result_archive") = std::nullopt,
        "random_sampling(archive, lower, upper, batch_size, seed=0, result_archive=None) -> Scheduler\n\nUniform "
        "samples of the box [lower, upper] (the *_rand baselines).");

  py::class_<qd::domains::LinearProjection>(
      m, "LinearProjection",
      "The CMA-MAE paper's LP benchmark (qd-reference 1.2): 'sphere' or 'rastrigin' on dim (even) variables, "
      "objective normalised to [0, 100], descriptors the clipped sums of the two halves of x.")
      .def(py::init([](Eigen::Index dim, const std::string& function) {
             QDGRASP_THROW_UNLESS(function == "sphere" || function == "rastrigin",
                                  "function: 'sphere' or 'rastrigin', got '", function, "'");
             return qd::domains::LinearProjection(
                 dim, function == "sphere" ? qd::domains::LpFunction::Sphere : qd::domains::LpFunction::Rastrigin);
           }),
           py::arg("dim"), py::arg("function") = "sphere")
      .def_property_readonly("dim", &qd::domains::LinearProjection::dim, "solution variables")
      .def_property_readonly("measure_bound", &qd::domains::LinearProjection::measure_bound,
                             "the descriptors lie in [-measure_bound, measure_bound]^2")
      .def("evaluate", [](const qd::domains::LinearProjection& lp, const Array& solutions) {
             const qd::Matrix x = columns_of(solutions, lp.dim(), "solutions");
             qd::EvaluationBatch<> out;
             out.resize(std::size_t(x.cols()), 2);
             lp(x, out);
             return py::make_tuple(array_of(out.objectives), rows_of_matrix(out.descriptors));
           },
           py::arg("solutions"), "evaluate(solutions (N, dim)) -> (objectives (N,), descriptors (N, 2))");
}

}  // namespace qdgrasp::python
