// CSV tables with a header row: profiles, histograms, time series.
#pragma once

#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "regolith/core/errors.hpp"

namespace regolith::io {

/// Writes rows of numbers under a header; numbers with 17 significant digits, so a
/// file read back gives the same doubles.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, std::vector<std::string> header) : out_(path), columns_(header.size()) {
    if (!out_) throw invalid_argument("regolith: cannot open CSV file '" + path + "' for writing");
    require(!header.empty(), "CSV header must name at least one column");
    for (std::size_t i = 0; i < header.size(); ++i) out_ << (i ? "," : "") << header[i];
    out_ << '\n';
    out_.precision(17);
  }

  void row(const std::vector<double>& values) {
    if (values.size() != columns_) {
      throw invalid_argument("regolith: CSV row has " + std::to_string(values.size()) + " values, header has " +
                             std::to_string(columns_));
    }
    for (std::size_t i = 0; i < values.size(); ++i) out_ << (i ? "," : "") << values[i];
    out_ << '\n';
  }
  void row(std::initializer_list<double> values) { row(std::vector<double>(values)); }

  [[nodiscard]] std::size_t columns() const noexcept { return columns_; }

 private:
  std::ofstream out_;
  std::size_t columns_;
};

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  /// Column index by name; throws if absent.
  [[nodiscard]] std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw invalid_argument("regolith: CSV has no column '" + name + "'");
  }
};

/// Reads a numeric CSV with a header row (the format CsvWriter writes, and user tables
/// such as a primary-flux environment). Lines starting with '#' are comments.
inline CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw invalid_argument("regolith: cannot open CSV file '" + path + "'");
  CsvTable t;
  std::string line;
  bool have_header = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (!have_header) {
      while (std::getline(ss, cell, ',')) t.header.push_back(cell);
      have_header = true;
      continue;
    }
    std::vector<double> r;
    while (std::getline(ss, cell, ',')) {
      try {
        r.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw invalid_argument("regolith: CSV file '" + path + "' has a non-numeric value '" + cell + "'");
      }
    }
    if (r.size() != t.header.size()) {
      throw invalid_argument("regolith: CSV file '" + path + "' has a row of " + std::to_string(r.size()) +
                             " values under a header of " + std::to_string(t.header.size()));
    }
    t.rows.push_back(std::move(r));
  }
  return t;
}

}  // namespace regolith::io
