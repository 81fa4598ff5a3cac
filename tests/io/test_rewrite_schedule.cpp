// io::RewriteSchedule, when a run rewrites its growing grasps.h5: every generation while the file
// is small, then on growth by a fraction, so the rows written over a run stay proportional to the
// final size (the quadratic cost of rewriting after every generation is what it replaces).
#include <catch2/catch.hpp>

#include "qdgrasp/io/acronym.hpp"

using namespace qdgrasp;

TEST_CASE("The dataset file is rewritten in proportion to the grasps found, not quadratically", "[io][acronym]") {
  io::RewriteSchedule schedule(0.25, 1000);
  CHECK_FALSE(schedule.due(0));  // nothing to write
  CHECK(schedule.due(500));
  schedule.written(500);
  CHECK_FALSE(schedule.due(500));  // written already
  CHECK(schedule.due(1000));       // still small: every generation
  schedule.written(1000);
  CHECK_FALSE(schedule.due(1200));  // grown by 20% only
  CHECK(schedule.due(1250));        // by 25%
  schedule.written(1250);
  CHECK(schedule.last_written() == 1250);

  // A run of 100,000 grasps, 500 per generation: rows written, and the last file's lag.
  io::RewriteSchedule run;
  std::size_t rows = 0, writes = 0, max_lag = 0;
  const std::size_t total = 100'000, batch = 500;
  for (std::size_t n = batch; n <= total; n += batch) {
    if (run.due(n)) {
      run.written(n);
      rows += n;
      ++writes;
    }
    max_lag = std::max(max_lag, n - run.last_written());
  }
  CHECK(rows < 6 * total);  // (1 + 1 / 0.25) * N + the small phase; every generation: ~100 * N
  CHECK(writes < 45);
  CHECK(double(max_lag) <= 0.25 * double(total));  // the file on disk is at most a quarter behind
}
