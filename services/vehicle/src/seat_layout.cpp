#include <cmath>
#include <filesystem>
#include <set>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "seat_layout.pb.h"

namespace busride::vehicle {

std::vector<seat_mount> load_seat_layout(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  fs::path path(name_or_path);
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       path.extension() == ".textproto" || path.extension() == ".json";
  if (!is_path) path = fs::path(config_dir()) / "seats" / (name_or_path + ".textproto");
  if (!fs::exists(path)) throw common::input_error(path.string(), "no such seat layout or file");
  config::SeatLayout layout;
  common::load_config(path, layout);
  const std::string text = path.extension() == ".json" ? "" : common::read_text_file(path);

  std::vector<seat_mount> mounts;
  std::set<std::string> ids;
  for (int i = 0; i < layout.seats_size(); ++i) {
    const auto& s = layout.seats(i);
    const auto [line, column] = common::find_field_location(text, "seats", i);
    const std::string where = common::location(path.string(), line, column);
    const std::string label = "seats[" + std::to_string(i) + "]";
    if (s.id().empty()) throw common::input_error(where, label + ".id: a seat needs an id");
    if (!ids.insert(s.id()).second)
      throw common::input_error(where, label + ".id: duplicate seat id '" + s.id() + "'");
    if (!std::isfinite(s.x_m()) || !std::isfinite(s.y_m()))
      throw common::input_error(where, label + " '" + s.id() + "': x_m and y_m must be finite");
    mounts.push_back({s.id(), s.x_m(), s.y_m(), where});
  }
  if (mounts.empty()) throw common::input_error(path.string(), "seats: the layout has no seats");
  return mounts;
}

std::vector<seat_mount> load_seat_layout(const std::string& name_or_path,
                                         const vehicle_model& model) {
  auto mounts = load_seat_layout(name_or_path);
  model.check_mounts(mounts);
  return mounts;
}

}  // namespace busride::vehicle
