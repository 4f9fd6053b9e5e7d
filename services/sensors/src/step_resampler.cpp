#include "busride/sensors/step_resampler.hpp"

#include <stdexcept>
#include <string>

namespace busride::sensors {

step_resampler::step_resampler(common::time_ns step_ns) : step_ns_(step_ns) {
  if (step_ns <= 0) throw std::invalid_argument("step_resampler: step must be positive");
}

void step_resampler::push(common::time_ns t, std::span<const double> values) {
  if (!started_) {
    started_ = true;
    origin_ = t;
  } else if (t - origin_ <= newest_t_) {
    throw std::invalid_argument("step_resampler: sample times must increase");
  }
  older_.swap(newest_);
  older_t_ = newest_t_;
  have_older_ = !older_.empty();
  newest_.assign(values.begin(), values.end());
  newest_t_ = t - origin_;
}

bool step_resampler::ready(common::step_index k) const {
  return started_ && newest_t_ >= common::step_time(k, step_ns_);
}

void step_resampler::at(common::step_index k, std::vector<double>& out) {
  const common::time_ns t = common::step_time(k, step_ns_);
  if (!ready(k)) throw std::logic_error("step_resampler: step " + std::to_string(k) + " not ready");
  if (newest_t_ == t || !have_older_) {
    out = newest_;
    return;
  }
  if (older_t_ > t)
    throw std::logic_error("step_resampler: step " + std::to_string(k) +
                           " lies before the samples kept (steps must be asked in order)");
  if (older_t_ == t) {
    out = older_;
    return;
  }
  // Between two samples. Callers push only until the step is ready, so older_ <= t < newest_.
  const double f = static_cast<double>(t - older_t_) / static_cast<double>(newest_t_ - older_t_);
  out.resize(newest_.size());
  for (std::size_t i = 0; i < newest_.size(); ++i)
    out[i] = older_[i] + f * (newest_[i] - older_[i]);
  resampled_ = true;
}

}  // namespace busride::sensors
