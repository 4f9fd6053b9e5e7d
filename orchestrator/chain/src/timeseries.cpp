#include "busride/chain/timeseries.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace busride::orchestration {

int timeseries::column_index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<double> timeseries::column(const std::string& name) const {
  const int c = column_index(name);
  if (c < 0) throw std::out_of_range("no signal named '" + name + "'");
  std::vector<double> out(rows());
  for (std::size_t r = 0; r < rows(); ++r) out[r] = at(r, static_cast<std::size_t>(c));
  return out;
}

void timeseries_collector::row(common::time_ns t, std::span<const double> values) {
  series_.time.push_back(t);
  series_.values.insert(series_.values.end(), values.begin(), values.end());
}

csv_sink::csv_sink(std::filesystem::path path)
    : path_(std::move(path)), partial_(path_.string() + ".partial"), file_(nullptr, &std::fclose) {}

void csv_sink::check(int rc) const {
  if (rc < 0)
    throw std::runtime_error(partial_.string() + ": write failed: " + std::strerror(errno));
}

bool csv_sink::to_stdout() const {
  return path_ == "-";
}

bool csv_sink::in_place() const {
  // Standard output, or something that is not a regular file (a device such as /dev/full, a
  // FIFO): written directly, never replaced by a renamed partial file.
  std::error_code ec;
  return to_stdout() ||
         (std::filesystem::exists(path_, ec) && !std::filesystem::is_regular_file(path_, ec));
}

void csv_sink::begin(const std::vector<std::string>& names) {
  if (to_stdout()) {
    partial_ = "standard output";
    file_ = {stdout, [](FILE*) { return 0; }};  // flushed and checked by end(), never closed
  } else if (in_place()) {
    partial_ = path_;
    file_.reset(std::fopen(path_.c_str(), "w"));
  } else {
    if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
    file_.reset(std::fopen(partial_.c_str(), "w"));
  }
  if (!file_)
    throw std::runtime_error(partial_.string() +
                             ": cannot open for writing: " + std::strerror(errno));
  check(std::fputs("time_s", file_.get()));
  for (const auto& n : names) check(std::fprintf(file_.get(), ",%s", n.c_str()));
  check(std::fputc('\n', file_.get()));
}

void csv_sink::row(common::time_ns t, std::span<const double> values) {
  FILE* out = file_.get();
  check(std::fprintf(out, "%lld.%09lld", static_cast<long long>(t / common::ns_per_second),
                     static_cast<long long>(t % common::ns_per_second)));
  for (double v : values) check(std::fprintf(out, ",%.17g", v));
  check(std::fputc('\n', out));
}

void csv_sink::end() {
  if (std::fflush(file_.get()) != 0)
    throw std::runtime_error(partial_.string() + ": write failed: " + std::strerror(errno));
  if (to_stdout()) {
    if (std::ferror(stdout)) throw std::runtime_error("standard output: write failed");
    file_.reset();
    return;
  }
  // fclose reports a failed final write (e.g. on a network file system): checked, not dropped.
  const int rc = std::fclose(file_.release());
  if (rc != 0)
    throw std::runtime_error(partial_.string() + ": close failed: " + std::strerror(errno));
  if (partial_ != path_) std::filesystem::rename(partial_, path_);
}

void timeseries_tee::begin(const std::vector<std::string>& names) {
  for (auto* s : sinks_) s->begin(names);
}
void timeseries_tee::row(common::time_ns t, std::span<const double> values) {
  for (auto* s : sinks_) s->row(t, values);
}
void timeseries_tee::end() {
  for (auto* s : sinks_) s->end();
}

void write_csv(const timeseries& series, const std::filesystem::path& path) {
  csv_sink out(path);
  out.begin(series.names);
  for (std::size_t r = 0; r < series.rows(); ++r)
    out.row(series.time[r],
            std::span<const double>(series.values).subspan(r * series.columns(), series.columns()));
  out.end();
}

}  // namespace busride::orchestration
