#pragma once
// The output sink of a distributed run (`--output-to TOPIC:SEAT=SINK`, issue 10): one seat's floor
// motion or body response written to a device — a serial line, a UDP address, a file or standard
// output — as CSV lines at the step rate, as they are published, so a shaker or motion platform
// can be driven by the simulation. The lines use busride's time-series names and precision
// (`time_s,<seat>.floor.z,<seat>.floor.vel_z,<seat>.floor.acc_z`), so a sink's file can be
// replayed as a sensor. The road (`road:both`) is written as the profile under the leading
// contact of each side, `time_s,left_m,right_m,left_rate_mps,right_rate_mps`: a road sensor's
// input.
#include "busride/component/component_host.hpp"

namespace busride::sensors {

// Runs the run's output of id rt.id() (common::output_spec::id()). Throws common::input_error
// when the run has no such output or its sink cannot be opened, and std::runtime_error naming
// the sink when a write or the close fails.
void run_output_component(dds::participant& p, runtime::component_runtime& rt,
                          const common::distributed_setup& d);

}  // namespace busride::sensors
