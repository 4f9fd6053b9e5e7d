#include "busride/orchestration/timeseries.hpp"

#include <cstdio>
#include <memory>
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

void write_csv(const timeseries& series, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  // Written to a temporary name and renamed, so a crash never leaves a half file under the real
  // name.
  const auto partial = std::filesystem::path(path.string() + ".partial");
  std::unique_ptr<FILE, int (*)(FILE*)> out(std::fopen(partial.c_str(), "w"), &std::fclose);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  std::fputs("time_s", out.get());
  for (const auto& n : series.names) std::fprintf(out.get(), ",%s", n.c_str());
  std::fputc('\n', out.get());
  for (std::size_t r = 0; r < series.rows(); ++r) {
    // Time is exact: k·h in integer ns printed as seconds with 9 decimals.
    const auto t = series.time[r];
    std::fprintf(out.get(), "%lld.%09lld", static_cast<long long>(t / common::ns_per_second),
                 static_cast<long long>(t % common::ns_per_second));
    for (std::size_t c = 0; c < series.columns(); ++c)
      std::fprintf(out.get(), ",%.17g", series.at(r, c));
    std::fputc('\n', out.get());
  }
  if (std::fflush(out.get()) != 0) throw std::runtime_error(path.string() + ": write failed");
  out.reset();
  std::filesystem::rename(partial, path);
}

}  // namespace busride::orchestration
