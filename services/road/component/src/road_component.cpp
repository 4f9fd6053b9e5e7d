// Road process: publishes the wheel inputs of every granted step (no inputs).
#include "busride/road/road_component.hpp"

#include <algorithm>

#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/road/road_stage.hpp"

namespace busride::road {

void run_road_component(dds::participant& p, runtime::component_runtime& rt,
                        const common::distributed_setup& d) {
  // The road samples the profile under the vehicle's tyres: the orchestrator ships their
  // positions from the vehicle model.
  road_stage stage(d.s, contacts_of(d.contacts));
  const auto steps = d.s.steps();
  auto out = p.create_writer<dds::wheel_input>(dds::topic::wheel_input, dds::qos_kind::data);
  dds::wheel_input sample;
  sample.run = rt.run();
  rt.start([&] { return out.matched() >= common::expected_wheel_readers(d); }, [] { return true; },
           [&] {
             dds::wheel_input probe;
             probe.run = rt.run();
             probe.k = runtime::probe_step;
             out.write(probe);
           },
           runtime::grant_policy(d.grant_window, steps));

  // A simulated road depends on nothing: it runs ahead of the grant by two batches, so the
  // vehicle always holds the next step's input when its grant comes, and it writes a batch of
  // steps per sample. In real time, where a sink of the road topic must see it on the clock, it
  // writes each step when it is granted.
  const auto batch = component::steps_per_sample(d);
  // It hears of the grant every lead_grant_stride steps (every step in real time).
  if (batch > 1) rt.set_lead(2 * std::max(batch, runtime::lead_grant_stride));
  Eigen::VectorXd u;
  const auto n = static_cast<std::size_t>(stage.size() / 2);
  component::clear_steps(sample);
  // Batch b holds steps b·batch .. its last; run_steps goes through the batches.
  const auto last_of = [&](common::step_index b) { return std::min(b * batch + batch - 1, steps); };
  rt.run_steps(
      0, steps / batch, [&](common::step_index b) { return rt.granted() >= last_of(b); },
      [&](common::step_index b) {
        for (auto k = b * batch; k <= last_of(b); ++k) {
          stage.sample(k, u);
          const auto at = component::add_step(sample, k, d.s.step_ns, n) * n;
          std::copy(u.data(), u.data() + n,
                    sample.elevation_m.begin() + static_cast<std::ptrdiff_t>(at));
          std::copy(u.data() + n, u.data() + 2 * n,
                    sample.elevation_rate_mps.begin() + static_cast<std::ptrdiff_t>(at));
        }
        component::write_steps(out, sample);
        for (auto k = b * batch; k <= last_of(b); ++k) rt.completed(k);
      },
      [] {},  // a batch is written whole
      [&](common::step_index b) { return "the grant of step " + std::to_string(last_of(b)); });
  rt.finish();
}

}  // namespace busride::road
