#pragma once
// Sampled signals of one run: a time column and named channels, written as the `simulate` CSV.
// A run hands its rows to a timeseries_sink as it produces them, so a long run (an 8-hour
// exposure) streams to its CSV and its metrics in memory that does not depend on its duration;
// the in-memory `timeseries` is one such sink, for tests and short runs.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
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

// Where a run's rows go: begin() once with the column names, then one row() per step in time
// order, then end() once the run is complete (not called when the run fails).
class timeseries_sink {
 public:
  virtual ~timeseries_sink() = default;
  virtual void begin(const std::vector<std::string>& names) = 0;
  virtual void row(common::time_ns t, std::span<const double> values) = 0;
  virtual void end() {}
};

// Collects the rows into a timeseries.
class timeseries_collector final : public timeseries_sink {
 public:
  void begin(const std::vector<std::string>& names) override { series_.names = names; }
  void row(common::time_ns t, std::span<const double> values) override;
  timeseries& series() { return series_; }

 private:
  timeseries series_;
};

// Streams the rows to a CSV: header `time_s,<names...>`, time exact (k·h in integer ns as seconds
// with 9 decimals), values at full round-trip precision (%.17g) so files compare exactly. Written
// to PATH.partial and renamed to PATH by end(): a reader never sees a half file under the real
// name, and a failed run leaves what it produced in PATH.partial. Every write and the close are
// checked: a full disk throws std::runtime_error naming the file. The path "-" is standard output
// (written in place: no partial file, no rename).
class csv_sink final : public timeseries_sink {
 public:
  explicit csv_sink(std::filesystem::path path);
  void begin(const std::vector<std::string>& names) override;
  void row(common::time_ns t, std::span<const double> values) override;
  void end() override;
  const std::filesystem::path& path() const { return path_; }

 private:
  void check(int rc) const;
  bool to_stdout() const;
  bool in_place() const;
  std::filesystem::path path_, partial_;
  std::unique_ptr<FILE, int (*)(FILE*)> file_;
};

// Hands every row to each sink in turn.
class timeseries_tee final : public timeseries_sink {
 public:
  explicit timeseries_tee(std::vector<timeseries_sink*> sinks) : sinks_(std::move(sinks)) {}
  void begin(const std::vector<std::string>& names) override;
  void row(common::time_ns t, std::span<const double> values) override;
  void end() override;

 private:
  std::vector<timeseries_sink*> sinks_;
};

// The CSV of a whole timeseries (through csv_sink).
void write_csv(const timeseries& series, const std::filesystem::path& path);

}  // namespace busride::orchestration
