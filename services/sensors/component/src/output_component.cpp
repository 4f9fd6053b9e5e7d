#include "busride/sensors/output_component.hpp"

#include <cinttypes>
#include <cstdio>

#include "busride/common/error.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/sensors/device_sink.hpp"
#include "busride/sensors/posix_fd.hpp"

namespace busride::sensors {
namespace {

// How long one line may wait for a device that does not take it.
constexpr common::time_ns write_timeout = common::ns_per_second;

void append_time(std::string& line, common::time_ns t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%" PRId64 ".%09" PRId64, t / common::ns_per_second,
                t % common::ns_per_second);
  line += buf;
}

void append_value(std::string& line, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, ",%.17g", v);
  line += buf;
}

// Streams one seat's (or the road's) value of every step as a line to the sink. V: what the
// subscription files per key; the road's WheelInput has one instance (key "").
template <class T, class V>
void stream_topic(runtime::component_runtime& rt, const common::distributed_setup& d,
                  const common::output_spec& o, runtime::subscription<T, V>& in,
                  const std::string& key, const std::string& header,
                  const std::function<void(const V&, std::string&)>& values) {
  const auto steps = d.s.steps();
  auto sink = open_line_sink(parse_device_sink(o.sink, o.option()));
  rt.add_drain([&] { in.drain(); });
  rt.start([&] { return in.matched() >= 1; },
           [&] { return in.inbox().has(key, runtime::probe_step); }, {},
           runtime::grant_policy(d.grant_window, steps));
  sink->write(header + "\n", monotonic_now() + write_timeout);
  std::string line;
  // What the wait looks for, in one capture: a std::function holds a lambda of up to two
  // pointers without allocating (issue 25: a step allocates nothing).
  struct wanted {
    const runtime::step_inbox<V>& in;
    const std::string& key;
    const common::output_spec& o;
    common::step_index k;
  } want{in.inbox(), key, o, 0};
  for (common::step_index k = 0; k <= steps; ++k) {
    want.k = k;
    rt.wait([&want] { return want.in.has(want.key, want.k); },
            [&want] {
              return want.o.topic + " of " + want.o.seat + " at step " + std::to_string(want.k);
            });
    line.clear();
    append_time(line, common::step_time(k, d.s.step_ns));
    values(in.inbox().at(key, k), line);
    line += '\n';
    sink->write(line, monotonic_now() + write_timeout);
    in.inbox().release_before(k + 1);
    rt.completed(k);
  }
  sink->close();
  rt.finish(std::to_string(steps + 1) + " lines to " + o.sink);
}

}  // namespace

void run_output_component(dds::participant& p, runtime::component_runtime& rt,
                          const common::distributed_setup& d) {
  const auto* o = common::find_output(d, rt.id());
  if (!o) throw common::input_error("component sink", "the run has no output '" + rt.id() + "'");
  const std::string& seat = o->seat;
  if (o->topic == "road") {
    // The profile under the leading contact of each side: what a road sensor replays (the rear
    // contacts follow wheelbase / speed later).
    std::size_t left = 0, right = 0;
    double left_x = -1e300, right_x = -1e300;
    const auto& tyres = d.contacts;
    for (std::size_t i = 0; i < tyres.size(); ++i) {
      auto& index = tyres[i].y_m > 0 ? left : right;
      auto& x = tyres[i].y_m > 0 ? left_x : right_x;
      if (tyres[i].x_m > x) index = i, x = tyres[i].x_m;
    }
    runtime::subscription<dds::wheel_input> in(p, dds::topic::wheel_input, rt.run(),
                                               component::wheel_steps_filer(d.s.step_ns));
    stream_topic<dds::wheel_input, dds::wheel_input>(
        rt, d, *o, in, "", "time_s,left_m,right_m,left_rate_mps,right_rate_mps",
        [=](const dds::wheel_input& w, std::string& line) {
          append_value(line, w.elevation_m.at(left));
          append_value(line, w.elevation_m.at(right));
          append_value(line, w.elevation_rate_mps.at(left));
          append_value(line, w.elevation_rate_mps.at(right));
        });
    return;
  }
  if (o->topic == "floor") {
    runtime::subscription<dds::floor_motion, component::seat_floor> in(
        p, dds::topic::floor_motion, rt.run(),
        [](dds::floor_motion& f, auto& inbox) { component::file_seats(f, inbox); });
    stream_topic<dds::floor_motion, component::seat_floor>(
        rt, d, *o, in, seat,
        "time_s," + seat + ".floor.z," + seat + ".floor.vel_z," + seat + ".floor.acc_z",
        [](const component::seat_floor& f, std::string& line) {
          append_value(line, f.z_m);
          append_value(line, f.z_dot_mps);
          append_value(line, f.z_ddot_mps2);
        });
    return;
  }
  const auto& points = d.body_points;
  std::string header = "time_s";
  for (const auto& pt : points) header += "," + seat + "." + pt + ".acc_z";
  header += "," + seat + ".seat.force_z";
  runtime::subscription<dds::body_response, component::seat_body> in(
      p, dds::topic::body_response, rt.run(), component::body_filer(points));
  stream_topic<dds::body_response, component::seat_body>(
      rt, d, *o, in, seat, header, [](const component::seat_body& b, std::string& line) {
        for (const double a : b.acc_mps2) append_value(line, a);
        append_value(line, b.seat_force_n);
      });
}

}  // namespace busride::sensors
