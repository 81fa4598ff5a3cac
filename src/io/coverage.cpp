// Coverage and reference sets (include/qdgrasp/io/coverage.hpp).
#include "qdgrasp/io/coverage.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "csv.hpp"
#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {


PositionKey position_key(double x, double y, double z) {
  // A key is an integer count of centimetres: a position beyond 1e12 m (or not finite) has none
  // (its conversion would be undefined), and no object is that large.
  constexpr double kLimit = 1e12;
  QDGRASP_THROW_UNLESS(std::abs(x) < kLimit && std::abs(y) < kLimit && std::abs(z) < kLimit, "position (", x, ", ", y,
                       ", ", z, ") is not finite or beyond 1e12 m");
  // std::nearbyint rounds half to even in the default rounding mode, as numpy's around does.
  return {std::int64_t(std::nearbyint(x * 100.0)), std::int64_t(std::nearbyint(y * 100.0)),
          std::int64_t(std::nearbyint(z * 100.0))};
}

namespace {

/// A file's position, its errors naming the file and the line.
PositionKey checked_key(double x, double y, double z, const std::filesystem::path& file, std::size_t line) {
  try {
    return position_key(x, y, z);
  } catch (const Error& e) {
    throw InvalidArgument(file.string() + ":" + std::to_string(line) + ": " + e.what());
  }
}

/// Fitness counts shakes survived: a small whole number.
int checked_fitness(double fitness, const std::filesystem::path& file, std::size_t line) {
  QDGRASP_THROW_UNLESS(fitness >= -1e6 && fitness <= 1e6, file.string(), ":", line, ": fitness ", fitness,
                       " is not a number of shakes");
  return int(std::lround(fitness));
}

}  // namespace

void ReferenceSet::add(const PositionKey& key, int fitness) {
  auto [it, inserted] = best_fitness.emplace(key, fitness);
  if (!inserted && fitness > it->second) it->second = fitness;
}

void ReferenceSet::merge(const ReferenceSet& other) {
  for (const auto& [key, fitness] : other.best_fitness) add(key, fitness);
}

geometry::Frame parse_frame(const std::string& text, const std::string& what) {
  QDGRASP_THROW_UNLESS(text == "mesh" || text == "com", what, ": must be mesh or com, got '", text, "'");
  return text == "mesh" ? geometry::Frame::Mesh : geometry::Frame::Com;
}

ReferenceSet successful_positions(const std::filesystem::path& run_dir, geometry::Frame frame) {
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(run_dir / "grasps.csv"), run_dir.string(),
                       ": not a run folder (no grasps.csv)");
  ReferenceSet out;
  const bool com = frame == geometry::Frame::Com;
  const std::filesystem::path file = run_dir / "grasps.csv";
  detail::read_csv(file, {"success", "fitness", com ? "com_x" : "x", com ? "com_y" : "y", com ? "com_z" : "z"},
                   [&](const std::vector<double>& v, std::size_t line) {
    if (v[0] > 0.5) out.add(checked_key(v[2], v[3], v[4], file, line), checked_fitness(v[1], file, line));
  });
  return out;
}

ReferenceSet read_reference(const std::filesystem::path& csv) {
  ReferenceSet out;
  detail::read_csv(csv, {"x", "y", "z", "fitness"}, [&](const std::vector<double>& v, std::size_t line) {
    out.add(checked_key(v[0], v[1], v[2], csv, line), checked_fitness(v[3], csv, line));
  });
  return out;
}

void write_reference(const std::filesystem::path& csv, const ReferenceSet& reference) {
  const std::filesystem::path tmp = csv.string() + ".tmp";
  {
    std::ofstream out(tmp);
    QDGRASP_THROW_UNLESS(out.good(), tmp.string(), ": cannot write");
    out << "x,y,z,fitness\n";
    for (const auto& [key, fitness] : reference.best_fitness) {
      out << double(key[0]) / 100.0 << ',' << double(key[1]) / 100.0 << ',' << double(key[2]) / 100.0 << ',' << fitness
          << '\n';
    }
    QDGRASP_THROW_UNLESS(out.good(), tmp.string(), ": write failed");
  }
  std::filesystem::rename(tmp, csv);
}

Coverage coverage(const ReferenceSet& run, const ReferenceSet& reference, int max_fitness) {
  Coverage c;
  c.max_fitness = max_fitness;
  c.reference_size = reference.size();
  for (const auto& [key, fitness] : reference.best_fitness) {
    const auto it = run.best_fitness.find(key);
    if (it != run.best_fitness.end()) ++c.covered;
    if (fitness >= max_fitness) {
      ++c.reference_robust;
      if (it != run.best_fitness.end() && it->second >= max_fitness) ++c.covered_robust;
    }
  }
  return c;
}

}  // namespace qdgrasp::io
