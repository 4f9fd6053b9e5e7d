#include "busride/sensors/output_component.hpp"

#include <cinttypes>
#include <cstdio>

#include "busride/common/error.hpp"
#include "busride/component/body_points.hpp"
#include "busride/occupant/occupant_model.hpp"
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

template <class T>
void stream_topic(dds::participant& p, runtime::component_runtime& rt,
                  const common::distributed_setup& d, const common::output_spec& o,
                  const char* topic, const std::string& header,
                  const std::function<void(const T&, std::string&)>& values) {
  const auto steps = d.s.steps();
  auto sink = open_line_sink(parse_device_sink(o.sink, o.option()));
  runtime::subscription<T> in(p, topic, rt.run(), [](const T& s) { return s.seat; });
  rt.add_drain([&] { in.drain(); });
  rt.start([&] { return in.matched() >= 1; },
           [&] { return in.inbox().has(o.seat, runtime::probe_step); }, {},
           runtime::grant_policy(d.grant_window, steps));
  sink->write(header + "\n", monotonic_now() + write_timeout);
  std::string line;
  for (common::step_index k = 0; k <= steps; ++k) {
    rt.wait([&] { return in.inbox().has(o.seat, k); },
            o.topic + " of seat " + o.seat + " at step " + std::to_string(k));
    line.clear();
    append_time(line, common::step_time(k, d.s.step_ns));
    values(in.inbox().at(o.seat, k), line);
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
  if (o->topic == "floor") {
    stream_topic<dds::floor_motion>(
        p, rt, d, *o, dds::topic::floor_motion,
        "time_s," + seat + ".floor.z," + seat + ".floor.vel_z," + seat + ".floor.acc_z",
        [](const dds::floor_motion& f, std::string& line) {
          append_value(line, f.z_m);
          append_value(line, f.z_dot_mps);
          append_value(line, f.z_ddot_mps2);
        });
    return;
  }
  const auto points = occupant::load_occupant_model(d.s.occupant)->point_names();
  component::check_body_points(points, "occupant model '" + d.s.occupant + "'");
  std::string header = "time_s";
  for (const auto& pt : points) header += "," + seat + "." + pt + ".acc_z";
  header += "," + seat + ".seat.force_z";
  stream_topic<dds::body_response>(p, rt, d, *o, dds::topic::body_response, header,
                                   [&](const dds::body_response& b, std::string& line) {
                                     for (const auto& pt : points)
                                       append_value(line, component::body_point(b, pt));
                                     append_value(line, b.seat_force_n);
                                   });
}

}  // namespace busride::sensors
