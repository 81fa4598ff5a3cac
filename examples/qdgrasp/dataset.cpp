// `qdgrasp dataset`: objects x hands x methods x seeds as one dataset folder, in shards, resumable
// (io/dataset.hpp has the folder's layout; docs/program.md "qdgrasp dataset").
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "qdgrasp/io/dataset.hpp"
#include "qdgrasp/io/file_lock.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

namespace {

std::vector<io::JobState> scan(const fs::path& dir, const io::DatasetPlan& plan) {
  std::vector<io::JobState> states;
  states.reserve(plan.jobs.size());
  for (const auto& job : plan.jobs) states.push_back(io::job_state(dir, job));
  return states;
}

struct Totals {
  std::size_t by_status[5] = {0, 0, 0, 0, 0};
  std::size_t grasps = 0, successes = 0, robust = 0;
  double wall = 0.0;
};

Totals totals(const std::vector<io::JobState>& states) {
  Totals t;
  for (const auto& s : states) {
    ++t.by_status[std::size_t(s.status)];
    if (s.status != io::JobStatus::Done) continue;
    t.grasps += s.grasps;
    t.successes += s.successes;
    t.robust += s.robust;
    t.wall += s.wall_seconds;
  }
  return t;
}

std::string totals_line(const Totals& t, std::size_t jobs) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu of %zu jobs done (%zu running, %zu incomplete, %zu pending, %zu failed); %zu grasps, %zu "
                "successes (%zu robust), %.0f s of runs",
                t.by_status[std::size_t(io::JobStatus::Done)], jobs, t.by_status[std::size_t(io::JobStatus::Running)],
                t.by_status[std::size_t(io::JobStatus::Incomplete)], t.by_status[std::size_t(io::JobStatus::Pending)],
                t.by_status[std::size_t(io::JobStatus::Failed)], t.grasps, t.successes, t.robust, t.wall);
  return line;
}

int merge(const fs::path& dir, const io::DatasetPlan& plan, const std::vector<io::JobState>& states) {
  const auto files = io::merge_dataset(dir, plan, states);
  for (const auto& m : files) {
    std::printf("%s: %zu grasps from %zu of %zu jobs\n", m.file.c_str(), m.grasps, m.jobs, m.jobs_planned);
  }
  std::printf("merged view of %s: %zu files under grasps/, meshes under meshes/\n", dir.string().c_str(), files.size());
  return 0;
}

}  // namespace

int dataset(const DatasetOptions& o) {
  const fs::path dir(o.out);
  const fs::path plan_file = dir / "dataset.yaml";
  if (o.status || o.merge) {
    QDGRASP_THROW_UNLESS(fs::exists(plan_file), "dataset ", (o.status ? "--status " : "--merge "), dir.string(),
                         ": no dataset.yaml there (not a dataset folder)");
    const io::DatasetPlan plan = io::load_dataset_plan(plan_file);
    const auto states = scan(dir, plan);
    io::write_index(dir, plan, states);
    if (o.status) {
      std::printf("%-60s %-10s %8s %9s %7s %9s\n", "job", "status", "grasps", "successes", "robust", "seconds");
      for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
        const auto& s = states[k];
        std::printf("%-60s %-10s %8zu %9zu %7zu %9.1f%s%s\n", plan.jobs[k].name.c_str(), io::to_string(s.status),
                    s.grasps, s.successes, s.robust, s.wall_seconds, s.message.empty() ? "" : "  ", s.message.c_str());
      }
      std::printf("%s; index in %s\n", totals_line(totals(states), plan.jobs.size()).c_str(),
                  (dir / "index.csv").string().c_str());
      return 0;
    }
    return merge(dir, plan, states);
  }

  io::DatasetPlan plan;
  if (o.plan_given) {
    QDGRASP_THROW_UNLESS(o.resume || o.plan_only || !fs::exists(plan_file), plan_file.string(),
                         ": a dataset is there already; add --resume to continue it (the same flags, or only --out)");
    plan = io::create_or_check_plan(
        dir, io::plan_dataset(o.base, io::expand_objects(o.objects), o.hands, o.methods, o.seeds));
  } else {
    QDGRASP_THROW_UNLESS(fs::exists(plan_file), "dataset --out ", dir.string(),
                         ": no dataset.yaml there; give --objects (and --hands, --methods, --seeds) to plan one");
    QDGRASP_THROW_UNLESS(o.resume, plan_file.string(), ": a dataset is there already; add --resume to continue it");
    plan = io::load_dataset_plan(plan_file);
  }
  if (o.plan_only) {
    io::write_index(dir, plan, scan(dir, plan));
    std::printf("dataset %s: %zu jobs planned in %s\n", dir.string().c_str(), plan.jobs.size(), plan_file.string().c_str());
    return 0;
  }
  const io::Shard shard = io::parse_shard(o.shard);
  std::vector<const io::DatasetJob*> mine;
  for (const auto& job : plan.jobs) {
    if (shard.contains(job)) mine.push_back(&job);
  }
  std::fprintf(stderr, "dataset %s: %s; shard %zu/%zu has %zu of the jobs\n", dir.string().c_str(),
               totals_line(totals(scan(dir, plan)), plan.jobs.size()).c_str(), shard.index, shard.count, mine.size());
  const auto t0 = std::chrono::steady_clock::now();
  double runs_seconds = 0.0;  // wall time of the runs this process made (their summary.json)
  std::size_t done = 0, ran = 0, failed = 0, elsewhere = 0;
  for (std::size_t n = 0; n < mine.size() && !g_stop.load(); ++n) {
    const io::DatasetJob& job = *mine[n];
    const fs::path run_dir = io::job_dir(dir, job);
    io::JobState state = io::job_state(dir, job);
    if (state.status == io::JobStatus::Done) {
      ++done;
      continue;
    }
    const auto j0 = std::chrono::steady_clock::now();
    bool resume = false;
    int status = 0;
    {
      const io::FileLock lock(io::job_lock_file(dir, job));
      if (!lock.held()) {  // another process (a resubmitted array task?) runs it
        ++elsewhere;
        std::fprintf(stderr, "  %s: running in another process, left to it\n", job.name.c_str());
        continue;
      }
      state = io::job_state(dir, job, /*locked_here=*/true);  // it may have completed while we looked
      if (state.status == io::JobStatus::Done) {
        ++done;
        continue;
      }
      fs::remove(run_dir / "error.txt");  // a failed job is tried again
      resume = fs::exists(run_dir / "checkpoint.bin") && fs::exists(run_dir / "config.yaml");
      try {
        io::RunConfig rc = io::job_config(plan, job);
        rc.search.threads = o.threads;
        status = run(rc, run_dir.string(), RunOptions{.resume = resume, .progress = false});
      } catch (const std::exception& e) {
        // One bad object must not stop a dataset of thousands: the job is marked failed, with why.
        fs::create_directories(run_dir);
        std::ofstream(run_dir / "error.txt") << e.what() << '\n';
        std::fprintf(stderr, "  %s: FAILED: %s\n", job.name.c_str(), e.what());
        ++failed;
        continue;
      }
    }
    if (status == 130) break;  // Ctrl-C / SIGTERM: the job's checkpoint keeps it
    ++ran;
    runs_seconds += eval::seconds_since(j0);
    state = io::job_state(dir, job);
    const double elapsed = eval::seconds_since(t0);
    const std::size_t left = mine.size() - n - 1;
    std::fprintf(stderr, "  [%zu/%zu] %s: %s%s, %zu grasps (%zu successes, %zu robust) in %.1f s; shard ETA %.0f s\n",
                 n + 1, mine.size(), job.name.c_str(), io::to_string(state.status), resume ? " (resumed)" : "",
                 state.grasps, state.successes, state.robust, eval::seconds_since(j0),
                 ran > 0 ? elapsed / double(ran) * double(left) : 0.0);
  }
  const double wall = eval::seconds_since(t0);
  const auto states = scan(dir, plan);
  io::write_index(dir, plan, states);
  const Totals t = totals(states);
  std::printf("dataset %s, shard %zu/%zu: %zu jobs run here, %zu already done, %zu left to other processes, %zu failed "
              "in %.1f s (%.2f%% over the runs' own %.1f s)\ndataset: %s\n",
              dir.string().c_str(), shard.index, shard.count, ran, done, elsewhere, failed, wall,
              runs_seconds > 0 ? 100.0 * (wall - runs_seconds) / runs_seconds : 0.0, runs_seconds,
              totals_line(t, plan.jobs.size()).c_str());
  if (g_stop.load()) return 130;
  if (t.by_status[std::size_t(io::JobStatus::Done)] == plan.jobs.size()) merge(dir, plan, states);
  else std::printf("the merged view is built when every job is done (or now with: qdgrasp dataset --merge --out %s)\n", dir.string().c_str());
  return failed > 0 ? 2 : 0;
}

}  // namespace qdgrasp::program
