// The Python module qdgrasp._qdgrasp (pybind11): hands, objects, priors and batch evaluation with
// numpy arrays in and out (scene.cpp, trampolines.cpp), the search and its files (search.cpp), and
// the QD core (qd.cpp). Evaluation and searches release the GIL. qdgrasp's InvalidArgument becomes
// ValueError and its Error RuntimeError, with the same messages.
#include "common.hpp"
#include "qdgrasp/common/error.hpp"
#include "qdgrasp/version.hpp"

PYBIND11_MODULE(_qdgrasp, m) {
  using namespace qdgrasp;
  m.doc() = "qdgrasp: 6-DoF grasp datasets by Quality-Diversity search with physics evaluation";
  m.attr("__version__") = std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                          std::to_string(kVersionPatch);
  // The base first: pybind11 tries the translators last-registered first.
  pybind11::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  pybind11::register_exception<InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  python::bind_scene(m);
  python::bind_search(m);
  python::bind_qd(m);
}
