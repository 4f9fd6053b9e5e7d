// Sensor-reader process: replays a recorded floor acceleration for one seat in place of the
// vehicle (acceleration only: displacement_valid = false), one sample per granted step.
#include "busride/sensors/sensor_component.hpp"

#include <spdlog/spdlog.h>

#include "busride/common/error.hpp"
#include "busride/sensors/floor_sensor_stage.hpp"

namespace busride::sensors {
namespace {

void run_floor_sensor(dds::participant& p, runtime::component_runtime& rt,
                      const common::distributed_setup& d, const component::component_options& o) {
  const auto steps = d.s.steps();
  const floor_sensor_stage stage(d.s, o.seat, o.csv, o.column);
  if (const auto note = stage.note(); !note.empty()) spdlog::warn("{}: {}", rt.id(), note);
  auto out = p.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data);
  dds::floor_motion sample;
  sample.seat = o.seat;
  sample.run = rt.run();
  sample.displacement_valid = false;  // an accelerometer: z and ż are not measured
  sample.source = "sensor:" + o.csv;
  rt.start([&] { return out.matched() >= common::expected_floor_readers(d); }, [] { return true; },
           [&] {
             dds::floor_motion probe = sample;
             probe.k = runtime::probe_step;
             out.write(probe);
           },
           runtime::grant_policy(d.grant_window, steps));
  for (common::step_index k = 0; k <= steps; ++k) {
    rt.wait([&] { return rt.granted() >= k; }, "the grant of step " + std::to_string(k));
    sample.k = k;
    sample.time_ns = common::step_time(k, d.s.step_ns);
    sample.z_ddot_mps2 = stage.acceleration(k);
    out.write(sample);
    rt.completed(k);
  }
  rt.finish();
}

}  // namespace

component::component_body sensor_component(const component::component_options& o) {
  if (o.csv.empty() || o.seat.empty())
    throw common::input_error("component sensor", "needs --csv FILE and --seat ID");
  return [o](dds::participant& p, runtime::component_runtime& rt,
             const common::distributed_setup& d) { run_floor_sensor(p, rt, d, o); };
}

}  // namespace busride::sensors
