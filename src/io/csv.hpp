// A small reader for the CSV files qdgrasp writes (private to src/io/): named columns, numbers,
// errors naming the file, the line and the column.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io::detail {

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

inline double number(const std::string& text, const std::filesystem::path& file, std::size_t line, const std::string& column) {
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


}  // namespace qdgrasp::io::detail
