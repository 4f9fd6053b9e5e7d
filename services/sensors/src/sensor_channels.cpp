#include "busride/sensors/sensor_channels.hpp"

#include <algorithm>

#include "busride/common/error.hpp"

namespace busride::sensors {
namespace {

int find(const stream_header& h, const std::string& name) {
  const auto it = std::find(h.channels.begin(), h.channels.end(), name);
  return it == h.channels.end() ? -1 : static_cast<int>(it - h.channels.begin());
}

int find_first(const stream_header& h, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (const int i = find(h, n); i >= 0) return i;
  return -1;
}

std::string listing(const stream_header& h) {
  std::string out;
  for (const auto& c : h.channels) out += (out.empty() ? "" : ", ") + c;
  return "the stream's channels: " + out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void add(channel_pick& p, const stream_header& h, int i) {
  p.index.push_back(static_cast<std::size_t>(i));
  p.names.push_back(h.channels[static_cast<std::size_t>(i)]);
}

}  // namespace

channel_pick pick_floor_channels(const stream_header& h, const std::string& seat,
                                 const std::string& column, const std::string& where) {
  int acc = -1;
  if (!column.empty()) {
    acc = find(h, column);
    if (acc < 0)
      throw common::input_error(where, "no channel '" + column + "' (" + listing(h) + ")");
  } else {
    acc = find_first(h, {seat + ".floor.acc_z", "floor.acc_z"});
    if (acc < 0) {
      int only = -1, count = 0;
      for (std::size_t i = 0; i < h.channels.size(); ++i)
        if (ends_with(h.channels[i], "acc_z")) only = static_cast<int>(i), ++count;
      if (count == 1)
        acc = only;
      else if (h.channels.size() == 1)
        acc = 0;
    }
    if (acc < 0)
      throw common::input_error(where, "no channel '" + seat +
                                           ".floor.acc_z' and no single vertical acceleration (" +
                                           listing(h) + "); choose one with --floor-column");
  }
  channel_pick p;
  add(p, h, acc);
  const int z = find_first(h, {seat + ".floor.z", "floor.z"});
  const int v = find_first(h, {seat + ".floor.vel_z", "floor.vel_z"});
  if (z >= 0 && v >= 0) {
    add(p, h, z);
    add(p, h, v);
    p.displacement = true;
  }
  return p;
}

channel_pick pick_body_channels(const stream_header& h, const std::string& seat,
                                const std::vector<std::string>& points, const std::string& where,
                                const std::map<std::string, std::string>& columns) {
  for (const auto& [point, column] : columns)
    if (std::find(points.begin(), points.end(), point) == points.end())
      throw common::input_error(
          where, "a channel for '" + point + "', which is not a point of the occupant model");
  channel_pick p;
  for (const auto& point : points) {
    if (const auto named = columns.find(point); named != columns.end()) {
      const int i = find(h, named->second);
      if (i < 0)
        throw common::input_error(where, "no channel '" + named->second + "' for body point '" +
                                             point + "' (" + listing(h) + ")");
      add(p, h, i);
      continue;
    }
    const int i = find_first(h, {seat + "." + point + ".acc_z", point + ".acc_z", point});
    if (i < 0)
      throw common::input_error(where, "no channel for body point '" + point + "' (expected '" +
                                           seat + "." + point + ".acc_z'; " + listing(h) + ")");
    add(p, h, i);
  }
  return p;
}

road_channels pick_road_channels(const stream_header& h, const std::string& target,
                                 const std::string& where) {
  if (target != "both" && target != "left" && target != "right")
    throw common::input_error(
        where, "a road sensor's TARGET is both, left or right, got '" + target + "'");
  road_channels r;
  const int common_z = find(h, "elevation_m"), common_rate = find(h, "elevation_rate_mps");
  auto track = [&](const std::string& side, int& z, int& rate) {
    z = find(h, side + "_m");
    rate = find(h, side + "_rate_mps");
    if (z < 0) z = common_z, rate = common_rate;
    if (z < 0)
      throw common::input_error(where, "no channel '" + side + "_m' or 'elevation_m' for the " +
                                           side + " track (" + listing(h) + ")");
    r.names.push_back(h.channels[static_cast<std::size_t>(z)]);
    if (rate >= 0) r.names.push_back(h.channels[static_cast<std::size_t>(rate)]);
  };
  if (target != "right") track("left", r.left, r.left_rate);
  if (target != "left") track("right", r.right, r.right_rate);
  r.distance = find(h, "distance_m");
  if (r.distance >= 0) r.names.push_back("distance_m");
  return r;
}

}  // namespace busride::sensors
