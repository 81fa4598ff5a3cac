// src/eval/workspace_pool.hpp (internal to the physics back-ends): the workspaces a back-end keeps
// between evaluations (one simulated world each, built once and reset per evaluation), handed to
// the threads that evaluate, and the lease that gives one back on every path out of an evaluation.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

namespace qdgrasp::eval::detail {

template <class W>
class WorkspacePool {
 public:
  /// A free workspace, or make() when every one is in use.
  template <class Make>
  [[nodiscard]] std::unique_ptr<W> acquire(Make&& make) {
    {
      const std::lock_guard lock(mutex_);
      if (!free_.empty()) {
        auto w = std::move(free_.back());
        free_.pop_back();
        return w;
      }
    }
    return make();
  }
  void release(std::unique_ptr<W> w) {
    const std::lock_guard lock(mutex_);
    free_.push_back(std::move(w));
  }
  void clear() {
    const std::lock_guard lock(mutex_);
    free_.clear();
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<W>> free_;
};

/// One evaluation's workspace from `Scene::acquire()`, returned by `Scene::release()` on every
/// path out (exceptions included).
template <class Scene, class W>
class Lease {
 public:
  explicit Lease(Scene& scene) : scene_(scene), w_(scene.acquire()) {}
  ~Lease() { scene_.release(std::move(w_)); }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  W* operator->() const { return w_.get(); }
  W& operator*() const { return *w_; }

 private:
  Scene& scene_;
  std::unique_ptr<W> w_;
};

}  // namespace qdgrasp::eval::detail
