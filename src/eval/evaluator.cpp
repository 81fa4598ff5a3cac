// The back-end-independent part of the evaluator (include/qdgrasp/eval/evaluator.hpp).
#include "qdgrasp/eval/evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace qdgrasp::eval {

void Evaluator::check_grasp(const prior::Grasp& grasp) const {
  const Isometry3& pose = grasp.base_pose;
  QDGRASP_THROW_UNLESS(pose.matrix().allFinite(), "grasp: base_pose is not finite");
  const Eigen::Matrix3d r = pose.linear();
  QDGRASP_THROW_UNLESS((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && r.determinant() > 0.0,
                       "grasp: base_pose rotation is not a rotation (R^T R != I or det R <= 0)");
}

EvaluationResult Evaluator::evaluate(const EvaluationRequest& request) const {
  const auto start = std::chrono::steady_clock::now();
  if (const auto* invalid = std::get_if<prior::Invalid>(&request.grasp)) {
    EvaluationResult out;
    out.status = Status::InvalidPose;
    out.message = invalid->reason;
    out.time.total = seconds_since(start);
    return out;
  }
  const prior::Grasp& grasp = std::get<prior::Grasp>(request.grasp);
  check_grasp(grasp);
  EvaluationResult out = do_evaluate(grasp, request.id);
  out.is_valid = out.status != Status::InvalidPose && out.status != Status::Overlap;
  out.time.total = seconds_since(start);
  return out;
}

std::vector<EvaluationResult> Evaluator::evaluate_batch(std::span<const EvaluationRequest> requests,
                                                        unsigned threads) const {
  std::vector<EvaluationResult> results(requests.size());
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(std::max<std::size_t>(1, requests.size())));
  if (threads <= 1) {
    for (std::size_t i = 0; i < requests.size(); ++i) results[i] = evaluate(requests[i]);
    return results;
  }
  // Dynamic scheduling (evaluations differ in cost by 100x: an overlap is a few microseconds, a
  // shaken grasp milliseconds); each result lands in its request's slot, so the order of
  // completion does not matter. The first exception is rethrown after every worker stopped.
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    for (std::size_t i = next.fetch_add(1); i < requests.size(); i = next.fetch_add(1)) {
      try {
        results[i] = evaluate(requests[i]);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(requests.size());
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
  }
  if (error) std::rethrow_exception(error);
  return results;
}

}  // namespace qdgrasp::eval
