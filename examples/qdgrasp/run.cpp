// `qdgrasp run`: a grasp search and its run folder (docs/program.md), thin over io::run_search,
// which writes the files; here are the signals, the progress line and the exit status.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "qdgrasp/io/run_folder.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};

namespace {

extern "C" void on_signal(int) { g_stop.store(true); }

}  // namespace

int run(const io::RunConfig& rc, const std::string& out, const RunOptions& options) {
  rc.validate();
  const Scene scene = load_scene(rc.hand, rc.object, rc.assets, rc.object_options());
  const fs::path dir = out.empty() ? fs::path("runs") / (rc.search.method.name + "_seed" + std::to_string(rc.search.seed))
                                   : fs::path(out);
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A file-size limit (ulimit -f) kills with SIGXFSZ by default; ignored, the write that passes
  // it fails with EFBIG instead, and the run ends with an error naming the file, its files whole.
  std::signal(SIGXFSZ, SIG_IGN);
  io::RunFolderOptions folder;
  folder.resume = options.resume;
  folder.stop = &g_stop;
  folder.keep_dataset = false;
  folder.log = [](const std::string& line) { std::fprintf(stderr, "qdgrasp: %s\n", line.c_str()); };
  const std::size_t budget = rc.search.budget;
  folder.on_generation = [&](const io::GenerationReport& g) {
    if (!options.progress || g.replayed) return true;
    const pipeline::IterationStats& s = g.stats;
    const double rate = s.wall_seconds > 0 ? double(s.evaluations_all) / s.wall_seconds : 0.0;
    const double eta = rate > 0 ? double(budget > s.evaluations ? budget - s.evaluations : 0) / rate : 0.0;
    const std::string cov = g.coverage ? ", cvg " + std::to_string(g.coverage->cvg()) : std::string();
    // The budget counts valid evaluations and is checked after a generation, as the seed's loop
    // does (protocol 10: stop once n_eval > budget), so a run makes up to a batch more than asked.
    std::fprintf(stderr, "%sgeneration %zu: %zu valid evaluations (budget %zu%s; %zu in all), %.0f evals/s, %zu "
                 "successes (%zu robust) in %zu cells%s, ETA %.0f s%s",
                 tty ? "\r" : "", s.generation, s.evaluations, budget,
                 s.evaluations > budget ? ", passed: the run ends with this generation" : "", s.evaluations_all, rate,
                 s.successes, s.robust, s.success_cells, cov.c_str(), eta, tty ? "   " : "\n");
    return true;
  };
  const io::RunResult result = io::run_search(rc, dir, folder, {scene.hand, scene.object, nullptr, nullptr});
  if (tty && options.progress) std::fputc('\n', stderr);
  const pipeline::IterationStats& last = result.last;
  if (options.progress) std::printf("%zu successful grasps (%zu robust) from %zu valid evaluations (budget %zu; the run "
              "stops after the first generation that passes it) in %.1f s; dataset in %s\n",
              last.successes, last.robust, last.evaluations, budget, last.wall_seconds,
              fs::absolute(dir).string().c_str());
  return result.interrupted ? 130 : 0;
}

}  // namespace qdgrasp::program
