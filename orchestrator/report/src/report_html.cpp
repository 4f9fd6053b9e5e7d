#include <sys/wait.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/spectral.hpp"
#include "busride/evaluator/workplace_limits.hpp"
#include "busride/occupant/biodynamic_response.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/report/report.hpp"

#include "busride/report/gnuplot.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::orchestration {
namespace fs = std::filesystem;

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string gp(const std::string& s) {
  return gnuplot_quote(s);
}

std::string band_colour(double a_w) {
  return comfort_band_colour(a_w);
}

using plot = gnuplot_plot;

void write_text(const fs::path& path, const std::string& text) {
  write_text_file(path, text);
}

}  // namespace

std::string comfort_band_colour(double a_w) {
  if (a_w < 0.315) return "#1a9850";
  if (a_w < 0.5) return "#91cf60";
  if (a_w < 0.8) return "#fee08b";
  if (a_w < 1.25) return "#fc8d59";
  if (a_w < 2.0) return "#d73027";
  return "#7f0000";
}

std::vector<double> floor_transmissibility(const std::string& vehicle_name, double x_m, double y_m,
                                           const std::vector<double>& f_hz) {
  const auto model = vehicle::vehicle_model::load(vehicle_name);
  const Eigen::VectorXd g = model.floor_point_gradient(x_m, y_m);
  const auto contacts = static_cast<Eigen::Index>(model.contacts().size());
  std::vector<double> out;
  for (double f : f_hz) {
    const double w = 2.0 * M_PI * f;
    Eigen::VectorXcd u(2 * contacts);
    u.head(contacts).setConstant(1.0);
    u.tail(contacts).setConstant(std::complex<double>(0.0, w));
    const std::complex<double> h =
        g.cast<std::complex<double>>().dot(model.frequency_response(w) * u);
    out.push_back(std::abs(h));
  }
  return out;
}

namespace {

using results_by_id = std::map<std::string, const config::ScenarioResult*>;

// Time histories and PSDs of the scenarios that kept their time series.
std::string series_section(const study& st, const results_by_id& by_id,
                           const results_layout& layout, const fs::path& plot_dir,
                           std::vector<plot>& plots) {
  std::string series_html;
  for (const auto& cell : st.scenarios) {
    const auto ts_path = layout.scenario(cell.spec.id) / "timeseries.csv";
    if (!by_id.count(cell.spec.id) || !fs::exists(ts_path)) continue;
    const auto ts = read_timeseries_csv(ts_path);
    if (ts.rows() < 16) continue;
    const double fs_hz = 1.0 / common::to_seconds(ts.time[1] - ts.time[0]);
    // At most two seats per plot keep it readable (a map scenario has every seat).
    std::vector<std::string> seats(
        cell.spec.seats.begin(),
        cell.spec.seats.begin() + std::min<std::size_t>(2, cell.spec.seats.size()));
    std::vector<std::string> channels;
    for (const auto& seat : seats)
      for (const auto& p : cell.points)
        if (ts.column_index(seat + "." + p + ".acc_z") >= 0)
          channels.push_back(seat + "." + p + ".acc_z");
    if (channels.empty()) continue;
    const std::string stem = cell.spec.id;
    std::vector<std::vector<double>> columns;
    for (const auto& c : channels) columns.push_back(ts.column(c));
    const std::vector<std::span<const double>> signals(columns.begin(), columns.end());
    for (auto& p :
         overlay_plots(plot_dir, stem, cell.spec.id, channels, signals, fs_hz,
                       common::to_seconds(ts.time.front()), "vertical acceleration (m/s^2)"))
      plots.push_back(std::move(p));
    series_html += fmt::format(
        "<h3>{0}</h3>\n<img src=\"plots/{1}.time.png\" alt=\"time history {0}\" width=\"960\">\n"
        "<img src=\"plots/{1}.psd.png\" alt=\"PSD {0}\" width=\"960\">\n",
        html_escape(cell.spec.id), html_escape(stem));
  }
  return series_html;
}

// Frequency response and modes of every vehicle of the study.
std::string vehicle_section(const study& st, const fs::path& plot_dir, std::vector<plot>& plots) {
  std::string frf_html;
  std::set<std::string> vehicles_done;
  for (const auto& cell : st.scenarios) {
    if (!vehicles_done.insert(cell.spec.vehicle + "|" + cell.spec.seat_layout).second) continue;
    const auto model = vehicle::vehicle_model::load(cell.spec.vehicle);
    const auto layout_seats = vehicle::load_seat_layout(cell.spec.seat_layout, model);
    std::vector<double> f;
    for (int i = 0; i <= 400; ++i)
      f.push_back(0.1 * std::pow(10.0, 2.5 * i / 400.0));  // 0.1–31.6 Hz
    std::vector<vehicle::seat_mount> seats;
    for (const auto& id : cell.spec.seats) {
      for (const auto& m : layout_seats)
        if (m.id == id) seats.push_back(m);
      if (seats.size() == 2) break;
    }
    std::vector<std::vector<double>> h;
    for (const auto& s : seats)
      h.push_back(floor_transmissibility(cell.spec.vehicle, s.x_m, s.y_m, f));
    std::string dat;
    for (std::size_t k = 0; k < f.size(); ++k) {
      dat += fmt::format("{:.6g}", f[k]);
      for (const auto& col : h) dat += fmt::format(" {:.6g}", col[k]);
      dat += "\n";
    }
    const std::string stem = "frf." + model.name();
    write_text(plot_dir / (stem + ".dat"), dat);
    const auto modes = model.modes();
    std::string cmd = fmt::format(
        "set title {}\nset xlabel 'frequency (Hz)'\nset ylabel '|floor z / road z| (all wheels in "
        "phase)'\n"
        "set logscale x\nset grid\nset key outside right\n",
        gp("Floor response to the road at the seats of " + model.name()));
    for (const auto& m : modes)
      if (m.mode.frequency_hz > 0.1 && m.mode.frequency_hz < 31.6)
        cmd +=
            fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lc rgb '#888888'\n",
                        m.mode.frequency_hz);
    cmd += "plot ";
    for (std::size_t i = 0; i < seats.size(); ++i)
      cmd += fmt::format("{}{} using 1:{} with lines lw 2 title {}", i ? ", " : "",
                         gp((plot_dir / (stem + ".dat")).string()), i + 2, gp(seats[i].id));
    plots.push_back({stem + ".png", "Frequency response, " + model.name(),
                     cmd + "\nunset arrow\nunset logscale\n"});
    frf_html += fmt::format(
        "<h3>{0}</h3>\n<img src=\"plots/{1}.png\" alt=\"frequency response {0}\" width=\"960\">\n"
        "<table><tr><th>mode</th><th>f (Hz)</th><th>undamped f (Hz)</th><th>ζ</th><th>dominant "
        "DOF</th></tr>\n",
        html_escape(model.name()), html_escape(stem));
    for (std::size_t i = 0; i < modes.size(); ++i)
      frf_html += fmt::format(
          "<tr><td>{}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{}</td></tr>\n", i + 1,
          modes[i].mode.frequency_hz, modes[i].mode.undamped_frequency_hz,
          modes[i].mode.damping_ratio, html_escape(modes[i].dominant_dof));
    // QCVN 09:2015/BGTVT, as `busride modes` states it, with each body mode's verdict.
    std::string checks;
    for (const auto& c : model.sprung_frequency_checks())
      checks += fmt::format("{}{} {:.3f} Hz: {}", checks.empty() ? "" : "; ", html_escape(c.dof),
                            c.frequency_hz, c.pass ? "pass" : "<b>FAIL</b>");
    frf_html += fmt::format(
        "</table>\n<p>Dashed lines: damped natural frequencies.</p>\n<p>QCVN 09:2015/BGTVT "
        "(sprung-mass natural frequency at full load at most {} Hz, undamped): {}.</p>\n",
        vehicle::qcvn_09_sprung_limit_hz, checks.empty() ? "no body mode found" : checks);
  }
  return frf_html;
}

// The occupants' seat-to-head transmissibility, beside the floor's.
std::string occupant_section(const study& st, const fs::path& plot_dir, std::vector<plot>& plots) {
  std::string frf_html;
  std::set<std::string> occupants_done;
  for (const auto& cell : st.scenarios) {
    if (!occupants_done.insert(cell.spec.occupant).second) continue;
    const auto model = occupant::load_occupant_model(cell.spec.occupant);
    const auto& points = model->point_names();
    if (std::find(points.begin(), points.end(), "head") == points.end()) continue;
    const auto r =
        occupant::compute_biodynamic_response(*model, occupant::frequency_grid(0.5, 20.0, 0.1));
    std::string dat;
    for (std::size_t k = 0; k < r.frequency_hz.size(); ++k)
      dat += fmt::format("{:.6g} {:.6g} {:.6g}\n", r.frequency_hz[k], std::abs(r.stht[k]),
                         std::abs(occupant::iso5982_stht_mean(r.frequency_hz[k])));
    std::string stem = "stht." + model->name();
    std::replace_if(
        stem.begin(), stem.end(), [](char c) { return c == '/' || c == ' '; }, '_');
    write_text(plot_dir / (stem + ".dat"), dat);
    const std::string file = gp((plot_dir / (stem + ".dat")).string());
    plots.push_back(
        {stem + ".png", "Seat-to-head transmissibility, " + model->name(),
         fmt::format("set title {}\nset xlabel 'frequency (Hz)'\nset ylabel '|head / {} "
                     "acceleration|'\nset logscale x\nset grid\nset key outside right\n"
                     "plot {} using 1:2 with lines lw 2 title {}, {} using 1:3 with lines dt 2 "
                     "lw 2 title 'ISO 5982:2001 idealized mean'\nunset logscale\n",
                     gp("Seat-to-head transmissibility of the occupant " + model->name()),
                     r.stht_base, file, gp(model->name()), file)});
    frf_html += fmt::format(
        "<h3>Occupant {0}</h3>\n<img src=\"plots/{1}.png\" alt=\"seat-to-head transmissibility "
        "{0}\" width=\"960\">\n<p>What the occupant adds to the floor's response above: head "
        "over {2} acceleration (driving point: {3}).</p>\n",
        html_escape(model->name()), html_escape(stem), html_escape(r.stht_base),
        html_escape(r.driving_point));
  }
  return frf_html;
}

// A seat-surface figure of the run at a seat (point "seat": SEAT, travel, ISO 2631-5).
std::optional<double> seat_surface_metric(const config::ScenarioResult& r, const std::string& seat,
                                          const std::string& metric) {
  for (const auto& m : r.metrics())
    if (m.seat() == seat && m.point() == evaluator::seat_point && m.metric() == metric)
      return m.value();
  return std::nullopt;
}

// Seat maps: every seat of a seat_map sweep, coloured by seat-surface a_w, and where the model
// has its seat, by SEAT (ISO 10326-1) and by the ISO 2631-5 compression dose S_ed.
std::string seat_map_section(const study& st, const results_by_id& by_id, const fs::path& plot_dir,
                             std::vector<plot>& plots) {
  std::string map_html;
  for (const auto& cell : st.scenarios) {
    if (!cell.seat_map || !by_id.count(cell.spec.id)) continue;
    const auto& r = *by_id.at(cell.spec.id);
    const std::string point =
        std::find(cell.points.begin(), cell.points.end(), "seat") != cell.points.end()
            ? "seat"
            : cell.points.front();
    std::map<std::string, double> a_w, seat_pct, s_ed;
    for (const auto& c : r.comfort())
      if (c.point() == point) a_w[c.seat()] = c.a_w();
    for (const auto& m : r.metrics())
      if (m.point() == evaluator::seat_point) {
        if (m.metric() == "seat_pct") seat_pct[m.seat()] = m.value();
        if (m.metric() == "shock_s_ed_mpa") s_ed[m.seat()] = m.value();
      }
    const auto model = vehicle::vehicle_model::load(cell.spec.vehicle);
    const auto mounts = vehicle::load_seat_layout(cell.spec.seat_layout, model);
    const auto& fl = model.floor();
    // One layer: the seats coloured by `values`, labelled with `format`.
    auto layer = [&](const std::map<std::string, double>& values, const std::string& stem,
                     const std::string& title, const std::string& heading, const std::string& alt,
                     const std::string& cblabel, const char* label) {
      std::string dat;
      double lo = 1e300, hi = 0;
      for (const auto& m : mounts) {
        if (!values.count(m.id)) continue;
        dat += fmt::format("{:.4f} {:.4f} {:.6g} \"{}\"\n", m.x_m, m.y_m, values.at(m.id), m.id);
        lo = std::min(lo, values.at(m.id));
        hi = std::max(hi, values.at(m.id));
      }
      if (dat.empty()) return;
      write_text(plot_dir / (stem + ".dat"), dat);
      std::string cmd = fmt::format(
          "set title {}\nset xlabel 'x (m, forward)'\nset ylabel 'y (m, left)'\nset size ratio "
          "-1\nset cblabel {}\nset palette defined (0 '#1a9850', 0.5 '#fee08b', 1 '#d73027')\n"
          "set cbrange [{:.6g}:{:.6g}]\nset xrange [{:.3f}:{:.3f}]\nset yrange [{:.3f}:{:.3f}]\n",
          gp(title), gp(cblabel), lo, hi > lo ? hi : lo + 1e-3,
          fl.defined() ? fl.x_min_m - 0.5 : -4.0, fl.defined() ? fl.x_max_m + 0.5 : 4.0,
          fl.defined() ? fl.y_min_m - 0.4 : -1.6, fl.defined() ? fl.y_max_m + 0.4 : 1.6);
      if (fl.defined())
        cmd += fmt::format(
            "set object 1 rect from {:.3f},{:.3f} to {:.3f},{:.3f} fs empty border lc rgb "
            "'#444444'\n",
            fl.x_min_m, fl.y_min_m, fl.x_max_m, fl.y_max_m);
      const std::string file = gp((plot_dir / (stem + ".dat")).string());
      cmd += fmt::format(
          "plot {0} using 1:2:3 with points pt 5 ps 4 lc palette notitle, "
          "{0} using 1:2:(sprintf('{1}',$3)) with labels font ',7' offset 0,1.6 notitle\n"
          "unset object 1\nset size noratio\nset autoscale\n",
          file, label);
      plots.push_back({stem + ".png", title, cmd});
      map_html += fmt::format("<h3>{}</h3>\n<img src=\"plots/{}.png\" alt=\"{}\" width=\"960\">\n",
                              html_escape(heading), html_escape(stem), html_escape(alt));
    };
    // The a_w map keeps its heading and file; the seat-surface layers follow it.
    layer(a_w, "map." + cell.spec.id,
          "Comfort map: " + cell.spec.id + " (ISO 2631-1 Wk a_w at the " + point + ")",
          cell.spec.id, "seat map " + cell.spec.id, "a_w (m/s^2), " + point, "%.2f");
    layer(seat_pct, "map-seat." + cell.spec.id,
          "SEAT map: " + cell.spec.id + " (ISO 10326-1, seat over floor a_w, Wk)",
          cell.spec.id + ": SEAT", "SEAT map " + cell.spec.id, "SEAT (%)", "%.0f");
    layer(s_ed, "map-shock." + cell.spec.id,
          "Spinal dose map: " + cell.spec.id + " (ISO 2631-5:2004 S_ed, daily 8 h)",
          cell.spec.id + ": ISO 2631-5 spinal dose", "spinal dose map " + cell.spec.id,
          "S_ed (MPa)", "%.2f");
  }
  return map_html;
}

// What the comfort tables count for their section's text.
struct comfort_counts {
  int shock_cells = 0;   // cells the §6.2 rule marks
  int qcvn27_above = 0;  // floors above a QCVN 27:2016/BYT weighted limit
};

// The floor's three axes at the seat (ISO 2631-1 §6.5), where the run rated them.
std::optional<double> floor_metric(const config::ScenarioResult& r, const std::string& seat,
                                   const std::string& metric) {
  for (const auto& m : r.metrics())
    if (m.seat() == seat && m.point() == evaluator::floor_point && m.metric() == metric)
      return m.value();
  return std::nullopt;
}

// A body point's a_w at a seat, coloured by its band, marked where it may understate a shock.
std::string point_cell(const config::ScenarioResult& r, const study_scenario& cell,
                       const std::string& seat, const std::string& p, comfort_counts& counts) {
  const config::PointComfort* found = nullptr;
  for (const auto& c : r.comfort())
    if (c.seat() == seat && c.point() == p) found = &c;
  if (!found) return "<td>–</td>";
  std::string bands;
  for (const auto& b : found->bands()) bands += (bands.empty() ? "" : " / ") + b;
  // ISO 2631-1 §6.2: where a_w may understate a shock-like record, VDV and MTVV and why.
  double vdv = 0, mtvv = 0, crest = 0;
  for (const auto& m : r.metrics())
    if (m.seat() == seat && m.point() == p) {
      if (m.metric() == "vdv") vdv = m.value();
      if (m.metric() == "mtvv") mtvv = m.value();
      if (m.metric() == "crest_factor") crest = m.value();
    }
  const auto why = evaluator::shock_reasons(found->a_w(), vdv, mtvv, crest,
                                            common::to_seconds(cell.spec.duration_ns));
  std::string shock;
  if (!why.empty()) {
    std::string reasons;
    for (const auto& w : why) reasons += (reasons.empty() ? "" : "; ") + w;
    shock = fmt::format(
        "<br><small class=\"shock\">shock-like ({}): VDV {:.3f} m/s^1.75, MTVV {:.3f} "
        "m/s²</small>",
        html_escape(reasons), vdv, mtvv);
    ++counts.shock_cells;
  }
  return fmt::format("<td style=\"background:{}\">{:.3f}<br><small>{}</small>{}</td>",
                     band_colour(found->a_w()), found->a_w(), html_escape(bands), shock);
}

// The floor's vector sum a_v at a seat, with QCVN 27:2016/BYT's verdict beside it.
std::string floor_cell(const config::ScenarioResult& r, const std::string& seat,
                       comfort_counts& counts) {
  const auto a_v = floor_metric(r, seat, "a_v_comfort");
  const auto health = floor_metric(r, seat, "a_v_health");
  const auto x = floor_metric(r, seat, "a_wx"), y = floor_metric(r, seat, "a_wy"),
             z = floor_metric(r, seat, "a_wz");
  if (!a_v || !health || !x || !y || !z) return "<td>–</td>";
  std::string bands;
  for (const auto& b : evaluator::comfort_bands(*a_v)) bands += (bands.empty() ? "" : " / ") + b;
  // QCVN 27:2016/BYT §2.2 weighted limits beside ISO 2631-1 (workplace_limits.hpp).
  const bool qcvn27 = *x <= evaluator::qcvn27_weighted_limit('x') &&
                      *y <= evaluator::qcvn27_weighted_limit('y') &&
                      *z <= evaluator::qcvn27_weighted_limit('z');
  if (!qcvn27) ++counts.qcvn27_above;
  return fmt::format(
      "<td style=\"background:{}\">{:.3f}<br><small>{}</small><br><small>x {:.3f}, y "
      "{:.3f}, z {:.3f}; health a_v {:.3f}; QCVN 27: {}</small></td>",
      band_colour(*a_v), *a_v, html_escape(bands), *x, *y, *z, *health,
      qcvn27 ? "within" : "above");
}

// The seat surface at a seat: SEAT, travel and the ISO 2631-5 dose, where the run rated them.
std::string seat_surface_cell(const config::ScenarioResult& r, const std::string& seat) {
  const auto pct = seat_surface_metric(r, seat, "seat_pct");
  const auto vdv_pct = seat_surface_metric(r, seat, "seat_vdv_pct");
  const auto travel = seat_surface_metric(r, seat, "travel_peak_m");
  const auto d_z = seat_surface_metric(r, seat, "shock_d_z_mps2");
  const auto s_ed = seat_surface_metric(r, seat, "shock_s_ed_mpa");
  const auto risk = seat_surface_metric(r, seat, "shock_r");
  if (!pct || !vdv_pct || !travel || !d_z || !s_ed || !risk) return "<td>–</td>";
  std::string over;
  if (const auto o = seat_surface_metric(r, seat, "travel_over_limit_m"); o && *o > 0)
    over = fmt::format("; <b>{:.1f} mm beyond its limit</b>", 1e3 * *o);
  return fmt::format(
      "<td>SEAT {:.0f} % (VDV {:.0f} %)<br><small>travel peak {:.1f} mm{}<br>D_z {:.2f} m/s², "
      "S_ed {:.3f} MPa, R {:.3f}</small></td>",
      *pct, *vdv_pct, 1e3 * *travel, over, *d_z, *s_ed, *risk);
}

// One sweep's comfort table: rows road × speed × seat, columns the points (and the floor).
std::string sweep_table(const std::string& sweep, const std::vector<const study_scenario*>& cells,
                        const results_by_id& by_id, comfort_counts& counts) {
  const auto& points = cells.front()->points;
  std::string table = fmt::format(
      "<h3>{}</h3>\n<table class=\"comfort\"><tr><th>road</th><th>km/h</th><th>seat</th>",
      html_escape(sweep));
  const auto& labels = cells.front()->point_labels;
  for (const auto& p : points) {
    const auto label = labels.find(p);
    table += "<th>" + html_escape(label == labels.end() ? p : p + " (" + label->second + ")") +
             " a_w (m/s²)</th>";
  }
  bool floor_rated = false;
  for (const auto* cell : cells)
    if (by_id.count(cell->spec.id))
      for (const auto& seat : cell->spec.seats)
        floor_rated = floor_rated || floor_metric(*by_id.at(cell->spec.id), seat, "a_v_comfort");
  if (floor_rated)
    table +=
        "<th>floor vector sum a_v (m/s²): x, y (Wd), z (Wk); comfort k = 1, 1, 1; health "
        "1.4, 1.4, 1</th>";
  bool surface_rated = false;
  for (const auto* cell : cells)
    if (by_id.count(cell->spec.id))
      for (const auto& seat : cell->spec.seats)
        surface_rated =
            surface_rated || seat_surface_metric(*by_id.at(cell->spec.id), seat, "seat_pct");
  if (surface_rated)
    table +=
        "<th>seat surface: SEAT (ISO 10326-1), travel, spinal dose (ISO 2631-5:2004, daily "
        "8 h; R: 20 years from age 20, 240 days a year)</th>";
  table += "</tr>\n";
  for (const auto* cell : cells) {
    if (!by_id.count(cell->spec.id)) continue;
    const auto& r = *by_id.at(cell->spec.id);
    for (const auto& seat : cell->spec.seats) {
      table += fmt::format("<tr><td>{}</td><td>{:g}</td><td>{}</td>", html_escape(cell->road),
                           cell->spec.speed_kmh, html_escape(seat));
      for (const auto& p : points) table += point_cell(r, *cell, seat, p, counts);
      if (floor_rated) table += floor_cell(r, seat, counts);
      if (surface_rated) table += seat_surface_cell(r, seat);
      table += "</tr>\n";
    }
  }
  return table + "</table>\n";
}

// Comfort tables: one per sweep, in the order the sweeps first appear.
std::string comfort_tables(const study& st, const results_by_id& by_id, comfort_counts& counts) {
  std::string tables;
  std::map<std::string, std::vector<const study_scenario*>> by_sweep;
  std::vector<std::string> sweep_order;
  for (const auto& cell : st.scenarios) {
    if (!by_sweep.count(cell.sweep)) sweep_order.push_back(cell.sweep);
    by_sweep[cell.sweep].push_back(&cell);
  }
  for (const auto& sweep : sweep_order)
    tables += sweep_table(sweep, by_sweep[sweep], by_id, counts);
  return tables;
}

// The comfort section: the bands and rules the tables apply, then the tables.
std::string comfort_section(const std::string& tables, const comfort_counts& counts) {
  const int shock_cells = counts.shock_cells, qcvn27_above = counts.qcvn27_above;
  return "<h2>Comfort (ISO 2631-1 Annex C)</h2>\n"
         "<p>Bands: &lt; 0.315 m/s² not uncomfortable; 0.315–0.63 a little uncomfortable; 0.5–1 "
         "fairly "
         "uncomfortable; 0.8–1.6 uncomfortable; 1.25–2.5 very uncomfortable; &gt; 2 extremely "
         "uncomfortable. The bands overlap; every band a value falls in is listed. Body points: "
         "weighting Wk (vertical). The floor at each seat, as a floor-fixed accelerometer reads it "
         "(fore-aft x and lateral y from pitch and roll, with the gravity component): x and y "
         "weighted Wd, z Wk, combined by the vector sum of ISO 2631-1 §6.5 with the seat-surface "
         "factors for comfort (§8.2.3) and health (§7.2.3). Beside it, Vietnam's workplace "
         "regulation QCVN 27:2016/BYT §2.2: weighted acceleration at most 0.38 m/s² on x and y "
         "and 0.54 m/s² on z" +
         (qcvn27_above > 0 ? fmt::format(" ({} floor(s) above it)", qcvn27_above)
                           : std::string(" (every floor within it)")) +
         ".</p>\n" +
         (shock_cells > 0
              ? fmt::format(
                    "<p>{} value(s) are marked shock-like: by ISO 2631-1 §6.2 the basic method "
                    "(a_w) may understate a record whose crest factor exceeds 9, whose MTVV / a_w "
                    "exceeds 1.5 or whose VDV / (a_w·T^¼) exceeds 1.75; VDV and MTVV are shown "
                    "beside them.</p>\n",
                    shock_cells)
              : std::string(
                    "<p>No value is shock-like by ISO 2631-1 §6.2 (crest factor ≤ 9, "
                    "MTVV / a_w ≤ 1.5, VDV / (a_w·T^¼) ≤ 1.75): a_w describes them.</p>\n")) +
         tables;
}

// The page: title, the study's description, how many scenarios have results, the sections, and
// a script that counts the images that loaded.
std::string page_html(const study& st, const config::Results& results, const std::string& body) {
  std::string missing;
  for (const auto& m : results.missing()) missing += (missing.empty() ? "" : ", ") + m;
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>busride report: "
      "{0}</title>\n"
      "<style>body{{font-family:sans-serif;margin:2em;max-width:1100px}} "
      "table{{border-collapse:collapse;margin:1em 0}}"
      " td,th{{border:1px solid #bbb;padding:2px 6px;text-align:right}} th{{background:#eee}}"
      " img{{display:block;margin:0.5em 0;max-width:100%}}</style>\n</head><body>\n"
      "<h1>busride report: {0}</h1>\n<p>{1}</p>\n<p>{2} of {3} scenarios have results{4}.</p>\n"
      "<p id=\"image-check\">images: not checked</p>\n{5}"
      "<script>\nwindow.addEventListener('load', function () {{\n"
      "  var imgs = Array.from(document.images);\n"
      "  var ok = imgs.filter(function (i) {{ return i.complete && i.naturalWidth > 0; "
      "}}).length;\n"
      "  var p = document.getElementById('image-check');\n"
      "  p.textContent = 'images loaded: ' + ok + ' of ' + imgs.length;\n"
      "  p.setAttribute('data-loaded', ok); p.setAttribute('data-total', "
      "imgs.length);\n}});\n</script>\n"
      "</body></html>\n",
      html_escape(st.name), html_escape(st.description), results.complete(), results.scenarios(),
      missing.empty() ? "" : " (missing: " + html_escape(missing) + ")", body);
}

}  // namespace

report_summary write_report(const study& st, const config::Results& results,
                            const results_layout& layout) {
  const fs::path plot_dir = layout.root / "plots";
  fs::create_directories(plot_dir);
  std::vector<plot> plots;

  results_by_id by_id;
  for (const auto& r : results.results()) by_id[r.id()] = &r;

  const std::string series_html = series_section(st, by_id, layout, plot_dir, plots);
  std::string frf_html = vehicle_section(st, plot_dir, plots);
  frf_html += occupant_section(st, plot_dir, plots);
  const std::string map_html = seat_map_section(st, by_id, plot_dir, plots);

  // gnuplot, once for every plot.
  report_summary summary;
  summary.plots = render_plots(plot_dir, plots);

  comfort_counts counts;
  const std::string tables = comfort_tables(st, by_id, counts);
  std::string body = comfort_section(tables, counts);
  if (!map_html.empty()) body += "<h2>Seat maps</h2>\n" + map_html;
  if (!frf_html.empty())
    body += "<h2>Vehicle frequency response and modes, occupant transmissibility</h2>\n" + frf_html;
  if (!series_html.empty()) body += "<h2>Time histories and PSDs</h2>\n" + series_html;

  write_file_atomically(layout.report_html(), page_html(st, results, body));
  summary.html = layout.report_html();
  return summary;
}

}  // namespace busride::orchestration
