// A small reader for the CSV files qdgrasp writes (private to src/io/): named columns, numbers,
// errors naming the file, the line and the column.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io::detail {

/// The cells of one CSV line; a cell in double quotes may hold commas, "" is a quote (RFC 4180,
/// without line breaks inside cells).
inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c != '"') {
        out.back() += c;
      } else if (i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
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

/// A whole CSV file as text cells, for tables whose columns are partly optional.
struct CsvTable {
  std::filesystem::path file;
  std::string header_line;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> lines;  // file line of each row (1 = the header)

  [[nodiscard]] std::optional<std::size_t> find(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    return std::nullopt;
  }
  /// The column's index; throws naming the file, the column and `why` it is needed.
  [[nodiscard]] std::size_t require(const std::string& name, const std::string& why = "") const {
    const auto i = find(name);
    QDGRASP_THROW_UNLESS(i.has_value(), file.string(), ": no column '", name, "'", why.empty() ? "" : " (" + why + ")",
                         " in the header '", header_line, "'");
    return *i;
  }
  [[nodiscard]] double number(std::size_t row, std::size_t column) const {
    return detail::number(rows[row][column], file, lines[row], header[column]);
  }
};

inline CsvTable read_table(const std::filesystem::path& file) {
  CsvTable t;
  t.file = file;
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.good(), file.string(), ": cannot open");
  QDGRASP_THROW_UNLESS(static_cast<bool>(std::getline(in, t.header_line)), file.string(), ": empty file (no header)");
  if (!t.header_line.empty() && t.header_line.back() == '\r') t.header_line.pop_back();
  t.header = split(t.header_line);
  std::string line;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto cells = split(line);
    QDGRASP_THROW_UNLESS(cells.size() == t.header.size(), file.string(), ":", n, ": ", cells.size(),
                         " columns, the header has ", t.header.size());
    t.rows.push_back(std::move(cells));
    t.lines.push_back(n);
  }
  return t;
}

}  // namespace qdgrasp::io::detail
