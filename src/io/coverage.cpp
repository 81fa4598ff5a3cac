// Coverage and reference sets (include/qdgrasp/io/coverage.hpp).
#include "qdgrasp/io/coverage.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double number(const std::string& text, const std::filesystem::path& file, std::size_t line, const std::string& column) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  QDGRASP_THROW_UNLESS(used == text.size() && !text.empty() && std::isfinite(v), file.string(), ":", line, ": column '",
                       column, "' is not a finite number: '", text, "'");
  return v;
}

/// Rows of a CSV file with a header, as values of the named columns.
template <typename Row>
void read_csv(const std::filesystem::path& file, const std::vector<std::string>& columns, Row&& row) {
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.good(), file.string(), ": cannot open");
  std::string line;
  QDGRASP_THROW_UNLESS(static_cast<bool>(std::getline(in, line)), file.string(), ": empty file (no header)");
  const auto header = split(line);
  std::vector<std::size_t> index;
  for (const auto& c : columns) {
    std::size_t i = 0;
    while (i < header.size() && header[i] != c) ++i;
    QDGRASP_THROW_UNLESS(i < header.size(), file.string(), ": no column '", c, "' in the header '", line, "'");
    index.push_back(i);
  }
  std::vector<double> values(columns.size());
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto cells = split(line);
    QDGRASP_THROW_UNLESS(cells.size() == header.size(), file.string(), ":", n, ": ", cells.size(), " columns, the header has ",
                         header.size());
    for (std::size_t k = 0; k < columns.size(); ++k) values[k] = number(cells[index[k]], file, n, columns[k]);
    row(values, n);
  }
}

}  // namespace

PositionKey position_key(double x, double y, double z) {
  // std::nearbyint rounds half to even in the default rounding mode, as numpy's around does.
  return {std::int64_t(std::nearbyint(x * 100.0)), std::int64_t(std::nearbyint(y * 100.0)),
          std::int64_t(std::nearbyint(z * 100.0))};
}

void ReferenceSet::add(const PositionKey& key, int fitness) {
  auto [it, inserted] = best_fitness.emplace(key, fitness);
  if (!inserted && fitness > it->second) it->second = fitness;
}

void ReferenceSet::merge(const ReferenceSet& other) {
  for (const auto& [key, fitness] : other.best_fitness) add(key, fitness);
}

ReferenceSet successful_positions(const std::filesystem::path& run_dir) {
  ReferenceSet out;
  read_csv(run_dir / "grasps.csv", {"success", "fitness", "x", "y", "z"}, [&](const std::vector<double>& v, std::size_t) {
    if (v[0] > 0.5) out.add(position_key(v[2], v[3], v[4]), int(std::lround(v[1])));
  });
  return out;
}

ReferenceSet read_reference(const std::filesystem::path& csv) {
  ReferenceSet out;
  read_csv(csv, {"x", "y", "z", "fitness"}, [&](const std::vector<double>& v, std::size_t) {
    out.add(position_key(v[0], v[1], v[2]), int(std::lround(v[3])));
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
