#pragma once
// Which columns of a live stream a sensor publishes (issue 10). The names follow busride's own
// time series (`<seat>.floor.acc_z`, `<seat>.head.acc_z`, ...), so a run's timeseries.csv can be
// replayed as a measurement; a stream of one seat may drop the seat prefix.
#include <map>
#include <string>
#include <vector>

#include "busride/sensors/csv_line.hpp"

namespace busride::sensors {

struct channel_pick {
  std::vector<std::size_t> index;  // into stream_header::channels, in publishing order
  std::vector<std::string> names;
  bool displacement = false;  // floor: z and vel_z are measured too (index 1, 2)
};

// Floor: the acceleration (`column`, else `<seat>.floor.acc_z`, `floor.acc_z`, the only `*acc_z`
// channel or the only channel), then — when the stream has both — `<seat>.floor.z` and
// `<seat>.floor.vel_z`. Throws common::input_error at `where` listing the stream's channels.
channel_pick pick_floor_channels(const stream_header& h, const std::string& seat,
                                 const std::string& column, const std::string& where);

// Body: one acceleration per point of the occupant model: the column `columns` names for it
// (e.g. head → CB3_40_Z of the source study's export), else `<seat>.<point>.acc_z`,
// `<point>.acc_z` or `<point>`. Throws common::input_error at `where` naming the missing point.
channel_pick pick_body_channels(const stream_header& h, const std::string& seat,
                                const std::vector<std::string>& points, const std::string& where,
                                const std::map<std::string, std::string>& columns = {});

// Road: the measured elevation of the tracks (TARGET both, left or right): `left_m` / `right_m`,
// or `elevation_m` for every measured track; optionally their rates (`left_rate_mps`,
// `right_rate_mps`, `elevation_rate_mps`) — else the sensor differentiates — and `distance_m` when
// the profile is sampled against distance rather than time. An unmeasured track is level.
struct road_channels {
  int left = -1, right = -1;            // elevation, m (-1: level)
  int left_rate = -1, right_rate = -1;  // m/s (-1: differentiated)
  int distance = -1;                    // m (-1: sampled against time)
  std::vector<std::string> names;       // the channels used
};
road_channels pick_road_channels(const stream_header& h, const std::string& target,
                                 const std::string& where);

}  // namespace busride::sensors
