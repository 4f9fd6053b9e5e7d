// Sensor-reader process: replays a recorded floor acceleration for one seat in place of the
// vehicle (acceleration only: displacement_valid = false), one sample per granted step.
#include <spdlog/spdlog.h>

#include "busride/orchestration/adapters.hpp"
#include "busride/orchestration/distributed.hpp"
#include "busride/sensors/floor_replay.hpp"

namespace busride::orchestration::adapter {

void sensor(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d,
            const component_options& o) {
  const auto steps = d.s.steps();
  sensors::replay_options ro;
  ro.column = o.column;
  const auto replay = sensors::floor_replay::from_csv(o.csv, o.seat, d.s.step_ns, steps, ro);
  if (replay.resampled())
    spdlog::warn("{}: {} is sampled at {} Hz; resampled linearly to the run's {} Hz", rt.id(),
                 o.csv, replay.record_rate_hz(), 1e9 / static_cast<double>(d.s.step_ns));
  auto out = p.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data);
  dds::floor_motion sample;
  sample.seat = o.seat;
  sample.run = rt.run();
  sample.displacement_valid = false;  // an accelerometer: z and ż are not measured
  sample.source = "sensor:" + o.csv;
  rt.start([&] { return out.matched() >= expected_floor_readers(d); }, [] { return true; },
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
    sample.z_ddot_mps2 = replay.acceleration(k);
    out.write(sample);
    rt.completed(k);
  }
  rt.finish();
}

}  // namespace busride::orchestration::adapter
