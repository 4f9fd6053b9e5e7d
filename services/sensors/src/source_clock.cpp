#include "busride/sensors/source_clock.hpp"

#include <cmath>
#include <stdexcept>

namespace busride::sensors {

source_clock::source_clock(common::time_ns block_ns) : block_ns_(block_ns) {
  if (block_ns <= 0) throw std::invalid_argument("source_clock: the block must be positive");
}

void source_clock::add(common::time_ns device_ns, common::time_ns arrival_ns) {
  const low s{device_ns, arrival_ns - device_ns};
  const auto block = device_ns / block_ns_;
  if (samples_++ == 0 || block != current_block_) {
    if (samples_ > 1) {  // the block before is whole
      if (!have_first_) {
        first_ = current_;
        have_first_ = true;
      } else {
        last_ = current_;
        have_last_ = true;
        drift_ = static_cast<double>(last_.lag - first_.lag) /
                 static_cast<double>(last_.device - first_.device);
      }
    }
    current_block_ = block;
    current_ = s;
  } else if (s.lag < current_.lag) {
    current_ = s;
  }
}

common::time_ns source_clock::offset_ns() const {
  // The latest whole block's envelope point, carried to t = 0 along the drift; the block going
  // on lowers it when one of its samples came earlier than that predicts.
  const low& ref = have_last_ ? last_ : have_first_ ? first_ : current_;
  auto at_zero = [&](const low& l) {
    return l.lag -
           static_cast<common::time_ns>(std::llround(drift_ * static_cast<double>(l.device)));
  };
  const auto predicted = at_zero(ref);
  const auto now = at_zero(current_);
  return now < predicted ? now : predicted;
}

common::time_ns source_clock::arrival_of(common::time_ns device_ns) const {
  return offset_ns() + device_ns +
         static_cast<common::time_ns>(std::llround(drift_ * static_cast<double>(device_ns)));
}

}  // namespace busride::sensors
