#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <fmt/format.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/scenario_text.hpp"

namespace busride::orchestration {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_number(const std::string& s, const std::string& where) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size()) throw common::input_error(where, "not a number: '" + s + "'");
  return v;
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::string& text) {
  // Something that is not a regular file (a device such as /dev/full, a FIFO, a folder) is
  // written in place: renaming a file over it would replace a device node.
  std::error_code kind_ec;
  const bool in_place = fs::exists(path, kind_ec) && !fs::is_regular_file(path, kind_ec);
  const fs::path tmp =
      in_place ? path : fs::path(path.string() + ".tmp." + std::to_string(::getpid()));
  auto fail = [&](const char* what) {
    const int err = errno;
    std::error_code ec;
    if (!in_place) fs::remove(tmp, ec);  // no partial file left behind
    throw std::runtime_error(path.string() + ": " + what + " (" + std::strerror(err ? err : EIO) +
                             ")");
  };
  errno = 0;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot open for writing");
    out << text;
    out.flush();
    if (!out) fail("write failed");
    // The close reports a final write that failed (a full disk, a network file system).
    out.close();
    if (!out) fail("close failed");
  }
  if (in_place) return;
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot move the written file into place (" + why +
                             ")");
  }
}

void write_metrics_csv(const std::vector<metric_row>& rows, const fs::path& path) {
  std::string text = "seat,point,metric,value,unit\n";
  for (const auto& r : rows)
    text += fmt::format("{},{},{},{:.17g},{}\n", r.seat, r.point, r.metric, r.value, r.unit);
  write_file_atomically(path, text);
}

std::vector<metric_row> read_metrics_csv(const fs::path& path) {
  std::istringstream in(common::read_text_file(path));
  std::string line;
  int n = 0;
  std::vector<metric_row> rows;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line, ',');
    if (header.empty()) {
      header = f;
      if (header.size() < 5 || header[0] != "seat" || header[1] != "point" ||
          header[2] != "metric" || header[3] != "value" || header[4] != "unit")
        throw common::input_error(common::location(path.string(), n, 1),
                                  "expected header seat,point,metric,value,unit");
      continue;
    }
    if (f.size() != header.size())
      throw common::input_error(common::location(path.string(), n, 1),
                                fmt::format("{} fields, expected {}", f.size(), header.size()));
    rows.push_back(
        {f[0], f[1], f[2], parse_number(f[3], common::location(path.string(), n, 0)), f[4]});
  }
  if (header.empty()) throw common::input_error(path.string(), "empty metrics file");
  return rows;
}

timeseries read_timeseries_csv(const fs::path& path) {
  std::istringstream in(common::read_text_file(path));
  std::string line;
  timeseries ts;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    auto f = split(line, ',');
    if (ts.names.empty()) {
      if (f.empty() || f[0] != "time_s")
        throw common::input_error(common::location(path.string(), n, 1), "expected time_s header");
      ts.names.assign(f.begin() + 1, f.end());
      continue;
    }
    if (f.size() != ts.names.size() + 1)
      throw common::input_error(common::location(path.string(), n, 1), "wrong number of fields");
    const std::string where = common::location(path.string(), n, 0);
    ts.time.push_back(static_cast<common::time_ns>(std::llround(parse_number(f[0], where) * 1e9)));
    for (std::size_t i = 1; i < f.size(); ++i) ts.values.push_back(parse_number(f[i], where));
  }
  return ts;
}

bool scenario_finished(const results_layout& layout, const study_scenario& cell) {
  const auto dir = layout.scenario(cell.spec.id);
  std::error_code ec;
  if (!fs::exists(dir / "metrics.csv", ec) || !fs::exists(dir / "scenario.textproto", ec))
    return false;
  if (cell.keep_timeseries && !fs::exists(dir / "timeseries.csv", ec)) return false;
  try {
    return common::read_text_file(dir / "scenario.textproto") == to_text(cell.spec);
  } catch (const std::exception&) {
    return false;
  }
}

config::Results collect_results(const study& st, const results_layout& layout,
                                const std::vector<std::size_t>& selection) {
  std::vector<std::size_t> cells = selection;
  if (cells.empty())
    for (std::size_t i = 0; i < st.scenarios.size(); ++i) cells.push_back(i);
  config::Results out;
  out.set_study(st.name);
  out.set_scenarios(static_cast<unsigned>(cells.size()));
  for (std::size_t i : cells) {
    const auto& cell = st.scenarios.at(i);
    if (!scenario_finished(layout, cell)) {
      out.add_missing(cell.spec.id);
      continue;
    }
    auto* r = out.add_results();
    r->set_id(cell.spec.id);
    r->set_sweep(cell.sweep);
    r->set_road(cell.road);
    r->set_speed_kmh(cell.spec.speed_kmh);
    r->set_vehicle(cell.spec.vehicle);
    r->set_occupant(cell.spec.occupant);
    // The sweep's timing of the run that produced it (none for folders of older sweeps).
    const auto timing = layout.scenario(cell.spec.id) / "timing.textproto";
    if (std::error_code ec; fs::exists(timing, ec)) {
      config::ScenarioTiming t;
      if (google::protobuf::TextFormat::ParseFromString(common::read_text_file(timing), &t)) {
        r->set_setup_s(t.setup_s());
        r->set_stepping_s(t.stepping_s());
      }
    }
    for (const auto& m : read_metrics_csv(layout.scenario(cell.spec.id) / "metrics.csv")) {
      const auto& point = m.point;  // the model's name (the report shows the study's beside it)
      // The floor and the seat surface's own figures are kept whatever points the study lists.
      if (point != evaluator::floor_point &&
          !(point == evaluator::seat_point && evaluator::is_seat_surface_metric(m.metric)) &&
          std::find(cell.points.begin(), cell.points.end(), point) == cell.points.end())
        continue;
      auto* v = r->add_metrics();
      v->set_seat(m.seat);
      v->set_point(point);
      v->set_metric(m.metric);
      v->set_value(m.value);
      v->set_unit(m.unit);
      if (m.metric == "a_w") {
        auto* c = r->add_comfort();
        c->set_seat(m.seat);
        c->set_point(point);
        c->set_a_w(m.value);
        for (const auto& band : evaluator::comfort_bands(m.value)) c->add_bands(band);
      }
    }
  }
  out.set_complete(static_cast<unsigned>(out.results_size()));
  return out;
}

void write_results_csv(const config::Results& results, const fs::path& path) {
  std::string text =
      "scenario,sweep,road,speed_kmh,vehicle,occupant,seat,point,metric,value,unit\n";
  for (const auto& r : results.results())
    for (const auto& m : r.metrics())
      text += fmt::format("{},{},{},{:g},{},{},{},{},{},{:.9g},{}\n", r.id(), r.sweep(), r.road(),
                          r.speed_kmh(), r.vehicle(), r.occupant(), m.seat(), m.point(), m.metric(),
                          m.value(), m.unit());
  write_file_atomically(path, text);
}

void write_summary_json(const google::protobuf::Message& results, const fs::path& path) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  const auto status = google::protobuf::util::MessageToJsonString(results, &json, options);
  if (!status.ok())
    throw std::runtime_error("cannot print summary: " + std::string(status.message()));
  write_file_atomically(path, json);
}

}  // namespace busride::orchestration
