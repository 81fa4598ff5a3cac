// Priors and evaluators written in Python: the base classes qdgrasp.Prior and
// qdgrasp.CustomEvaluator, whose overrides the C++ search calls (pybind11 trampolines; each call
// takes the GIL, so Python priors and evaluators run one at a time whatever the thread count).
#pragma once

#include <variant>

#include "common.hpp"
#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::python {

/// A prior as Python names it: a method name (its prior) or a qdgrasp.Prior.
using PriorArg = std::variant<std::string, std::shared_ptr<prior::Prior>>;
/// An engine as Python names it: 'bullet', 'mujoco', 'both', or a qdgrasp.CustomEvaluator.
using EngineArg = std::variant<std::string, std::shared_ptr<eval::Evaluator>>;

[[nodiscard]] std::shared_ptr<const prior::Prior> prior_of(const PriorArg& arg, const gripper::Gripper& hand);
[[nodiscard]] std::shared_ptr<const eval::Evaluator> evaluator_of(const EngineArg& engine, const HandRef& hand,
                                                                  const ObjectRef& object,
                                                                  const eval::BulletOptions& options,
                                                                  const eval::MujocoSettings& mujoco);

/// qdgrasp.Grasp, qdgrasp.PriorScene, qdgrasp.Prior, qdgrasp.CustomEvaluator.
void bind_grasp_types(py::module_& m);

}  // namespace qdgrasp::python
