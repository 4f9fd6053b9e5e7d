// `busride evaluate FILE.csv`: ISO 2631-1 rating of recorded or simulated accelerations.
// Works on measured data alone (no simulation): see busride/evaluator/acceleration_csv.hpp for
// the accepted layouts and which columns count as accelerations (others are skipped and listed).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/shock.hpp"
#include "busride/evaluator/weighting.hpp"
#include "busride/evaluator/workplace_limits.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"

namespace busride::cli {
namespace {

namespace ev = busride::evaluator;
using common::input_error;
using common::location;

struct evaluate_args {
  std::string file;
  std::vector<std::string> weightings;
  std::optional<double> exposure_h;
  bool json = false;
  bool shock = false;
  ev::shock_options shock_options;
};

struct evaluated_channel {
  const ev::channel_column* column;
  ev::channel_metrics metrics;
  std::optional<ev::qcvn27_check> qcvn27;  // x, y, z channels weighted Wd, Wd, Wk
};

json qcvn27_json(const ev::qcvn27_check& q) {
  json bands = json::array();
  for (const auto& b : q.bands)
    bands.push_back({{"centre_hz", num(b.centre_hz)},
                     {"rms", num(b.rms_mps2)},
                     {"limit", num(b.limit_mps2)},
                     {"within", b.within}});
  return {{"a_w_limit", num(q.weighted_limit_mps2)},
          {"weighted", q.weighted_within ? "within" : "above"},
          {"psd_resolution_hz", num(q.resolution_hz)},
          {"octave_bands", std::move(bands)},
          {"within", q.within()}};
}

std::string qcvn27_text(const std::string& channel, const ev::qcvn27_check& q) {
  const ev::qcvn27_band_result* worst = nullptr;  // the band nearest its limit
  for (const auto& b : q.bands)
    if (!worst || b.rms_mps2 / b.limit_mps2 > worst->rms_mps2 / worst->limit_mps2) worst = &b;
  std::string bands = "no octave band below Nyquist";
  if (worst)
    bands = fmt::format(
        "octave bands 1-{:g} Hz {} (nearest its limit: {:g} Hz, {:.3g} of {:.3g} m/s2)",
        q.bands.back().centre_hz,
        std::all_of(q.bands.begin(), q.bands.end(), [](const auto& b) { return b.within; })
            ? "within"
            : "ABOVE",
        worst->centre_hz, worst->rms_mps2, worst->limit_mps2);
  return fmt::format("QCVN 27:2016/BYT {:<17} a_w {:.4g} m/s2 against {:.2f}: {}; {}\n", channel,
                     q.a_w, q.weighted_limit_mps2, q.weighted_within ? "within" : "ABOVE", bands);
}

struct vector_group {
  std::string key;
  const evaluated_channel* axis[3] = {nullptr, nullptr, nullptr};
};

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? std::string(sep) : "") + items[i];
  return out;
}

// "row3.floor.acc_z" -> "row3.floor.acc_*": channels that differ only in the axis form a vector.
std::string vector_key(const std::string& name, char axis) {
  const auto pos = name.find_last_of(std::string{axis, static_cast<char>(std::toupper(axis))});
  if (pos == std::string::npos) return {};
  std::string key = name;
  key[pos] = '*';
  return key;
}

// One seat-surface triple rated per ISO 2631-5 (--shock).
struct shock_triple {
  std::string key;
  const ev::channel_column* axis[3];
  ev::shock_result result;
};

// The seat-surface triples of a table: `<seat>.seat.acc_z` with `<seat>.floor.acc_x` and
// `.acc_y` (a simulated seat: z from the model, x and y from the floor, the seat being rigid in
// x and y), and otherwise every x/y/z group of channels that differ only in the axis letter.
std::vector<shock_triple> seat_surface_triples(const ev::acceleration_table& table) {
  std::vector<shock_triple> out;
  std::vector<std::string> taken;  // group keys a simulated seat replaces
  for (const auto& c : table.channels) {
    const std::string suffix = ".seat.acc_z";
    if (c.name.size() <= suffix.size() ||
        c.name.compare(c.name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string seat = c.name.substr(0, c.name.size() - suffix.size());
    const auto* x = table.find(seat + ".floor.acc_x");
    const auto* y = table.find(seat + ".floor.acc_y");
    if (!x || !y) continue;
    out.push_back({seat + ".seat", {x, y, &c}, {}});
    taken.push_back(seat + ".floor.acc_*");
  }
  std::map<std::string, std::array<const ev::channel_column*, 3>> groups;
  for (const auto& c : table.channels) {
    if (c.axis != 'x' && c.axis != 'y' && c.axis != 'z') continue;
    const std::string key = vector_key(c.name, c.axis);
    if (key.empty() || std::find(taken.begin(), taken.end(), key) != taken.end()) continue;
    groups[key][c.axis - 'x'] = &c;
  }
  for (const auto& [key, g] : groups)
    if (g[0] && g[1] && g[2]) out.push_back({key, {g[0], g[1], g[2]}, {}});
  return out;
}

std::map<std::string, ev::weighting> parse_overrides(const evaluate_args& a,
                                                     const ev::acceleration_table& table) {
  std::map<std::string, ev::weighting> out;
  for (const auto& spec : a.weightings) {
    const auto eq = spec.rfind('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw input_error("--weighting " + spec, "expected CHANNEL=WEIGHTING, e.g. seat_z=wk");
    const std::string name = spec.substr(0, eq);
    const auto w = ev::parse_weighting(spec.substr(eq + 1));
    if (!w)
      throw input_error("--weighting " + spec, "unknown weighting '" + spec.substr(eq + 1) +
                                                   "' (use wk, wd, wc, we, wb, band or none)");
    if (!table.find(name)) {
      for (const auto& s : table.skipped)
        if (s.name == name)
          throw input_error(location(table.path, table.header_line, s.column),
                            "--weighting " + spec + ": column '" + name +
                                "' is not an acceleration: it is " + s.reason);
      std::vector<std::string> names;
      for (const auto& c : table.channels) names.push_back(c.name);
      throw input_error(location(table.path, table.header_line, 0),
                        "--weighting " + spec + ": no channel '" + name +
                            "' in the header (channels: " + join(names, ", ") + ")");
    }
    out[name] = *w;
  }
  return out;
}

int run_evaluate(const evaluate_args& a) {
  const ev::acceleration_table table = ev::read_acceleration_csv(a.file);
  for (const auto& n : table.notes) spdlog::info("{}: {}", a.file, n);
  for (const auto& s : table.skipped)
    spdlog::debug("{}: skipped column '{}': {}", location(a.file, table.header_line, s.column),
                  s.name, s.reason);
  if (a.exposure_h && !(*a.exposure_h > 0.0 && *a.exposure_h <= 24.0))
    throw input_error(
        "--exposure-h",
        fmt::format("daily exposure must be in (0, 24] hours, got {:.6g}", *a.exposure_h));
  const auto overrides = parse_overrides(a, table);

  std::vector<evaluated_channel> results;
  for (const auto& ch : table.channels) {
    ev::weighting w;
    if (auto it = overrides.find(ch.name); it != overrides.end()) {
      w = it->second;
    } else if (ch.axis == 'z') {
      w = ev::weighting::wk;
    } else if (ch.axis == 'x' || ch.axis == 'y') {
      w = ev::weighting::wd;
    } else {
      throw input_error(location(a.file, table.header_line, ch.column),
                        "cannot tell the axis of channel '" + ch.name +
                            "' from its name; name it ..._x/_y/_z or pass --weighting " + ch.name +
                            "=wk|wd|wc|we|wb|band|none");
    }
    if (w != ev::weighting::none &&
        (table.fs_hz < ev::min_sample_rate_hz || table.fs_hz > ev::max_sample_rate_hz))
      throw input_error(location(a.file, table.first_data_line + 1, 1),
                        fmt::format("sample rate {:.6g} Hz (time step {:.6g} s) is {} the {} Hz "
                                    "the {} weighting of channel '{}' supports",
                                    table.fs_hz, 1.0 / table.fs_hz,
                                    table.fs_hz < ev::min_sample_rate_hz ? "below" : "above",
                                    table.fs_hz < ev::min_sample_rate_hz ? 250 : 10000,
                                    ev::to_string(w), ch.name));
    ev::evaluation_options opt;
    opt.exposure_h = a.exposure_h;
    opt.health_k = (ch.axis == 'x' || ch.axis == 'y') ? 1.4 : 1.0;  // ISO 2631-1 7.2.3, seated
    results.push_back({&ch, ev::evaluate_channel(ch.samples, table.fs_hz, w, opt), std::nullopt});
    // Vietnam's workplace limits beside ISO 2631-1, for an axis weighted as the regulation does.
    if ((ch.axis == 'z' && w == ev::weighting::wk) ||
        ((ch.axis == 'x' || ch.axis == 'y') && w == ev::weighting::wd))
      results.back().qcvn27 =
          ev::check_qcvn27(ch.samples, table.fs_hz, ch.axis, results.back().metrics.a_w);
    // Never a silent NaN or infinity: a figure that did not stay finite is an error.
    const auto& m = results.back().metrics;
    for (const double v : {m.a_w, m.vdv, m.mtvv, m.mtvv_exponential, m.peak, m.crest_factor})
      if (!std::isfinite(v))
        throw busride::common::input_error(
            table.path, "channel '" + ch.name + "': its ISO 2631-1 figures are not finite (a_w " +
                            std::to_string(m.a_w) + ", VDV " + std::to_string(m.vdv) + ")");
  }

  // Vector sums for channel triples x/y/z weighted Wd/Wd/Wk (seat surface, ISO 2631-1 6.5).
  std::map<std::string, vector_group> groups;
  for (const auto& r : results) {
    const char axis = r.column->axis;
    if (axis != 'x' && axis != 'y' && axis != 'z') continue;
    const std::string key = vector_key(r.column->name, axis);
    if (key.empty()) continue;
    groups[key].key = key;
    groups[key].axis[axis - 'x'] = &r;
  }
  struct vector_total {
    std::string key;
    double comfort, health;
    std::vector<std::string> bands;
    std::vector<std::string> members;
  };
  std::vector<vector_total> totals;
  for (const auto& [key, g] : groups) {
    if (!g.axis[0] || !g.axis[1] || !g.axis[2]) continue;
    if (g.axis[0]->metrics.w != ev::weighting::wd || g.axis[1]->metrics.w != ev::weighting::wd ||
        g.axis[2]->metrics.w != ev::weighting::wk)
      continue;
    const double x = g.axis[0]->metrics.a_w, y = g.axis[1]->metrics.a_w, z = g.axis[2]->metrics.a_w;
    vector_total t{key,
                   ev::vector_sum(x, y, z, ev::comfort_seat_factors),
                   ev::vector_sum(x, y, z, ev::health_seat_factors),
                   {},
                   {}};
    t.bands = ev::comfort_bands(t.comfort);
    for (const auto* m : g.axis) t.members.push_back(m->column->name);
    totals.push_back(std::move(t));
  }
  // Daily exposure: the highest axis value decides (Directive 2002/44/EC, ISO 2631-1 7.2.3).
  const evaluated_channel* worst_a8 = nullptr;
  const evaluated_channel* worst_vdv = nullptr;
  for (const auto& r : results) {
    if (!r.metrics.exposure) continue;
    if (!worst_a8 || r.metrics.exposure->a8 > worst_a8->metrics.exposure->a8) worst_a8 = &r;
    if (!worst_vdv || r.metrics.exposure->vdv_exposure > worst_vdv->metrics.exposure->vdv_exposure)
      worst_vdv = &r;
  }

  // ISO 2631-5:2004 of every seat-surface triple; t_d is the daily exposure (8 h unless given).
  std::vector<shock_triple> shocks;
  ev::shock_options shock_opt = a.shock_options;
  if (a.shock) {
    if (a.exposure_h) shock_opt.daily_exposure_h = *a.exposure_h;
    try {
      ev::check(shock_opt);
    } catch (const std::invalid_argument& e) {
      throw input_error("--shock", e.what());
    }
    if (table.fs_hz < ev::shock_rate_hz)
      throw input_error(location(a.file, table.first_data_line + 1, 1),
                        fmt::format("--shock: sample rate {:.6g} Hz is below the 160 Hz ISO "
                                    "2631-5 resamples to",
                                    table.fs_hz));
    shocks = seat_surface_triples(table);
    if (shocks.empty())
      throw input_error(location(a.file, table.header_line, 0),
                        "--shock: no seat-surface triple in the header (x, y and z channels "
                        "that differ only in the axis letter, or <seat>.seat.acc_z with "
                        "<seat>.floor.acc_x and acc_y)");
    for (auto& t : shocks) {
      ev::shock_accumulator acc(table.fs_hz, shock_opt);
      for (std::size_t i = 0; i < table.samples; ++i)
        acc.add(t.axis[0]->samples[i], t.axis[1]->samples[i], t.axis[2]->samples[i]);
      try {
        t.result = acc.result();
      } catch (const std::invalid_argument& e) {
        throw input_error("--shock", e.what());
      }
    }
  }

  std::ostringstream out;
  if (a.json) {
    json channels = json::object();
    for (const auto& r : results) {
      const auto& m = r.metrics;
      json c = {{"column", r.column->column},
                {"axis", std::string(1, r.column->axis)},
                {"weighting", ev::to_string(m.w)},
                {"a_w", num(m.a_w)},
                {"vdv", num(m.vdv)},
                {"mtvv", num(m.mtvv)},
                {"mtvv_exponential", num(m.mtvv_exponential)},
                {"peak", num(m.peak)},
                {"crest_factor", num(m.crest_factor)},
                {"mtvv_ratio", num(m.mtvv_ratio)},
                {"vdv_ratio", num(m.vdv_ratio)},
                {"comfort_bands", m.comfort_bands}};
      if (m.exposure) {
        const auto& e = *m.exposure;
        c["exposure"] = {{"hours", num(e.hours)},
                         {"a8", num(e.a8)},
                         {"vdv_exposure", num(e.vdv_exposure)},
                         {"eu_a8", ev::to_string(e.eu_a8)},
                         {"eu_vdv", ev::to_string(e.eu_vdv)},
                         {"health_caution_zone", ev::to_string(e.health_caution)},
                         {"caution_zone_m_s2", {num(e.caution_lower), num(e.caution_upper)}}};
      }
      // Last, so that a reader of the flat figures above meets no nested object before them.
      if (r.qcvn27) c["qcvn27"] = qcvn27_json(*r.qcvn27);
      channels[r.column->name] = std::move(c);
    }
    json skipped = json::array();
    for (const auto& s : table.skipped)
      skipped.push_back({{"name", s.name}, {"column", s.column}, {"reason", s.reason}});
    json vector_sums = json::object();
    for (const auto& t : totals)
      vector_sums[t.key] = {{"channels", t.members},
                            {"a_v_comfort", num(t.comfort)},
                            {"a_v_health", num(t.health)},
                            {"comfort_bands", t.bands}};
    json doc = {{"file", a.file},
                {"layout", table.layout},
                {"sample_rate_hz", num(table.fs_hz)},
                {"samples", table.samples},
                {"duration_s", num(static_cast<double>(table.samples) / table.fs_hz)},
                {"channels", std::move(channels)},
                {"skipped", std::move(skipped)},
                {"totals", {{"vector_sums", std::move(vector_sums)}}}};
    if (worst_a8) {
      const auto& e8 = *worst_a8->metrics.exposure;
      const auto& ev4 = *worst_vdv->metrics.exposure;
      doc["totals"]["exposure"] = {{"hours", num(e8.hours)},
                                   {"a8", num(e8.a8)},
                                   {"a8_channel", worst_a8->column->name},
                                   {"eu_a8", ev::to_string(e8.eu_a8)},
                                   {"vdv_exposure", num(ev4.vdv_exposure)},
                                   {"vdv_channel", worst_vdv->column->name},
                                   {"eu_vdv", ev::to_string(ev4.eu_vdv)}};
    }
    if (a.shock) {
      json shock = json::object();
      for (const auto& t : shocks) {
        json o = {{"channels", {t.axis[0]->name, t.axis[1]->name, t.axis[2]->name}}};
        const auto values = ev::shock_values(t.result);
        const auto& defs = ev::shock_metrics();
        for (std::size_t q = 0; q < defs.size(); ++q) o[defs[q].name] = num(values[q]);
        shock[t.key] = std::move(o);
      }
      doc["shock"] = std::move(shock);
      doc["shock_exposure"] = {{"method", "ISO 2631-5:2004 Annex A"},
                               {"daily_exposure_h", num(shock_opt.daily_exposure_h)},
                               {"start_age_years", num(shock_opt.start_age_years)},
                               {"exposure_years", shock_opt.exposure_years},
                               {"days_per_year", num(shock_opt.days_per_year)}};
    }
    out << json_line(doc);
  } else {
    out << fmt::format("{}: {} samples at {:.6g} Hz ({:.6g} s), layout {}\n", a.file, table.samples,
                       table.fs_hz, static_cast<double>(table.samples) / table.fs_hz, table.layout);
    out << fmt::format("{:<28} {:>4} {:>10} {:>10} {:>10} {:>7}  {}\n", "channel", "W", "a_w m/s2",
                       "VDV", "MTVV", "crest", "comfort (ISO 2631-1 Annex C)");
    for (const auto& r : results) {
      const auto& m = r.metrics;
      out << fmt::format("{:<28} {:>4} {:>10.4g} {:>10.4g} {:>10.4g} {:>7.3g}  {}\n",
                         r.column->name, ev::to_string(m.w), m.a_w, m.vdv, m.mtvv, m.crest_factor,
                         join(m.comfort_bands, " / "));
    }
    for (const auto& r : results)
      if (r.qcvn27) out << qcvn27_text(r.column->name, *r.qcvn27);
    for (const auto& t : totals)
      out << fmt::format("vector sum {:<17} comfort a_v {:.4g} m/s2 ({}), health a_v {:.4g} m/s2\n",
                         t.key, t.comfort, join(t.bands, " / "), t.health);
    if (worst_a8) {
      const auto& e8 = *worst_a8->metrics.exposure;
      const auto& e4 = *worst_vdv->metrics.exposure;
      out << fmt::format(
          "daily exposure {:.3g} h: A(8) {:.3g} m/s2 ({}, EU action 0.5 / limit 1.15: {}); "
          "VDV {:.3g} m/s1.75 ({}, EU 9.1 / 21: {}); ISO 2631-1 caution zone "
          "{:.3g}-{:.3g} m/s2: {}\n",
          e8.hours, e8.a8, worst_a8->column->name, ev::to_string(e8.eu_a8), e4.vdv_exposure,
          worst_vdv->column->name, ev::to_string(e4.eu_vdv), e8.caution_lower, e8.caution_upper,
          ev::to_string(e8.health_caution));
    }
    for (const auto& t : shocks)
      out << fmt::format(
          "ISO 2631-5 {:<17} D_x {:.4g}, D_y {:.4g}, D_z {:.4g} m/s2; daily ({:.3g} h) D_zd "
          "{:.4g} m/s2, S_ed {:.4g} MPa, R {:.3g} (age {:g}, {} years, {:g} days a year)\n",
          t.key, t.result.d_x, t.result.d_y, t.result.d_z, shock_opt.daily_exposure_h,
          t.result.d_zd, t.result.s_ed, t.result.r, shock_opt.start_age_years,
          shock_opt.exposure_years, shock_opt.days_per_year);
    for (const auto& s : table.skipped)
      out << fmt::format("skipped column {} '{}': {}\n", s.column, s.name, s.reason);
  }
  std::cout << out.str();
  return exit_ok;
}

const registration reg{
    "evaluate", "rate accelerations in a CSV per ISO 2631-1 (a_w, VDV, MTVV, comfort, exposure)",
    [](CLI::App& sub) -> runner {
      auto args = std::make_shared<evaluate_args>();
      sub.add_option("file", args->file, "CSV: time in s, then accelerations in m/s^2")->required();
      sub.add_option("--weighting", args->weightings,
                     "CHANNEL=wk|wd|wc|we|wb|band|none (repeatable; wb: BS 6841); default wk for "
                     "z, wd for x/y");
      sub.add_option("--exposure-h", args->exposure_h,
                     "daily exposure in hours: A(8), VDV exposure, health caution zone");
      sub.add_flag("--json", args->json, "print one JSON object instead of a table");
      sub.add_flag("--shock", args->shock,
                   "ISO 2631-5:2004 spinal doses of every seat-surface triple (x, y, z): D_k, "
                   "daily D_zd (t_d: --exposure-h, else 8 h), S_ed, R");
      sub.add_option("--shock-age-years", args->shock_options.start_age_years,
                     "ISO 2631-5 R: age b at the start of exposure")
          ->capture_default_str();
      sub.add_option("--shock-exposure-years", args->shock_options.exposure_years,
                     "ISO 2631-5 R: years of exposure n")
          ->capture_default_str();
      sub.add_option("--shock-days-per-year", args->shock_options.days_per_year,
                     "ISO 2631-5 R: exposure days per year N")
          ->capture_default_str();
      return [args] { return run_evaluate(*args); };
    },
    "busride simulate --seats row3 --duration-s 2 --out h.csv && busride evaluate h.csv"};

}  // namespace
}  // namespace busride::cli
