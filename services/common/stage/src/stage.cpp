#include "busride/stage/stage.hpp"

#include <stdexcept>

namespace busride::stage {

std::vector<std::string> wheel_input_signals(const std::vector<std::string>& contact_names) {
  std::vector<std::string> signals;
  for (const auto& c : contact_names) signals.push_back(c + ".z");
  for (const auto& c : contact_names) signals.push_back(c + ".vel_z");
  return signals;
}

const std::vector<std::string>& floor_motion_signals() {
  static const std::vector<std::string> signals{"z", "vel_z", "acc_z", "acc_x", "acc_y"};
  return signals;
}

std::size_t output_port(const stage& s, std::string_view topic) {
  for (std::size_t i = 0; i < s.outputs().size(); ++i)
    if (s.outputs()[i].topic == topic) return i;
  throw std::invalid_argument("the " + std::string(s.kind()) + " stage has no output on topic '" +
                              std::string(topic) + "'");
}

}  // namespace busride::stage
