#pragma once
// Sampled signals of one run: a time column and named channels, written as the `simulate` CSV.
#include <filesystem>
#include <string>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::orchestration {

struct timeseries {
  std::vector<std::string> names;  // `<seat>.<point>.<quantity>`, e.g. row3.head.acc_z
  std::vector<common::time_ns> time;
  std::vector<double> values;  // row-major: time.size() rows × names.size() columns

  std::size_t rows() const { return time.size(); }
  std::size_t columns() const { return names.size(); }
  double at(std::size_t row, std::size_t column) const {
    return values[row * names.size() + column];
  }
  std::vector<double> column(const std::string& name) const;  // throws when absent
  int column_index(const std::string& name) const;            // -1 when absent
};

// CSV: header `time_s,<names...>`, full round-trip precision (%.17g) so files compare exactly.
void write_csv(const timeseries& series, const std::filesystem::path& path);

}  // namespace busride::orchestration
