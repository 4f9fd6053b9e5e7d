// Sensor-reader processes of a distributed run, each publishing the topic of the component it
// stands in for, one sample per granted step:
//  - a recorded floor acceleration CSV (--floor-from-csv) in place of the vehicle at one seat;
//  - a live sensor (--sensor floor|body:SEAT=SOURCE): a file, serial line, UDP socket or
//    standard input, read on its own thread (live_input), put on the step grid (step_resampler)
//    and published as FloorMotion in place of the vehicle or BodyResponse in place of the
//    occupant model. It reports what it saw (SensorSummary) when it finishes.
#include "busride/sensors/sensor_component.hpp"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "busride/common/error.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/sensors/floor_sensor_stage.hpp"
#include "busride/sensors/live_input.hpp"
#include "busride/sensors/sample_history.hpp"
#include "busride/sensors/sensor_channels.hpp"
#include "busride/sensors/source_clock.hpp"
#include "busride/sensors/step_resampler.hpp"
#include "run_summary.pb.h"

namespace busride::sensors {
namespace {

void run_floor_sensor(dds::participant& p, runtime::component_runtime& rt,
                      const common::distributed_setup& d, const component::component_options& o) {
  const auto steps = d.s.steps();
  const floor_sensor_stage stage(d.s, o.seat, o.csv, o.column);
  if (const auto note = stage.note(); !note.empty()) spdlog::warn("{}: {}", rt.id(), note);
  auto out = p.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data);
  // An accelerometer: z and ż are not measured.
  auto sample = component::floor_sample(rt.run(), "sensor:" + o.csv, {o.seat}, false);
  rt.start([&] { return out.matched() >= common::expected_floor_readers(d); }, [] { return true; },
           [&] {
             dds::floor_motion probe = sample;
             probe.k = runtime::probe_step;
             out.write(probe);
           },
           runtime::grant_policy(d.grant_window, steps));
  for (common::step_index k = 0; k <= steps; ++k) {
    rt.wait([&] { return rt.granted() >= k; },
            [k] { return "the grant of step " + std::to_string(k); });
    sample.k = k;
    sample.time_ns = common::step_time(k, d.s.step_ns);
    sample.z_ddot_mps2[0] = stage.acceleration(k);
    out.write(sample);
    rt.completed(k);
  }
  rt.finish();
}

std::string seconds_text(common::time_ns t) {
  return fmt::format("{:g} s", common::to_seconds(t));
}

// The live sensor: what it publishes is all that differs between kinds.
class live_sensor {
 public:
  live_sensor(dds::participant& p, runtime::component_runtime& rt,
              const common::distributed_setup& d, const common::sensor_spec& spec)
      : p_(p), rt_(rt), d_(d), spec_(spec), realtime_(d.realtime), resampler_(d.s.step_ns) {
    const auto uri = parse_sensor_source(spec.source, spec.option());
    input_.emplace(open_sensor_stream(uri));
    if (spec.kind == "body") points_ = d.body_points;
    if (spec.kind == "road") set_contact_delays();
  }

  void run() {
    const auto steps = d_.s.steps();
    spdlog::info("{}: waiting for the header and first sample from {} (at most {})", rt_.id(),
                 spec_.source, seconds_text(realtime_.input_timeout_ns));
    const auto give_up = monotonic_now() + realtime_.input_timeout_ns;
    create_writer();
    floor_ = component::floor_sample(rt_.run(), "sensor:" + spec_.source, {spec_.target}, true);
    body_ = component::body_sample(rt_.run(), "sensor:" + spec_.source, points_, {spec_.target});
    wheel_.run = rt_.run();
    rt_.start([&] { return readers_matched(); }, [&] { return first_sample(give_up); },
              [&] { publish_probe(); }, runtime::grant_policy(d_.grant_window, steps));
    // The run's clock is the sources' (issue 25): step k is granted once sample k is in.
    send_clock();

    for (common::step_index k = 0; k <= steps; ++k) {
      rt_.wait([&] { return rt_.granted() >= k; },
               [k] { return "the grant of step " + std::to_string(k); });
      const auto granted_at = monotonic_now();
      step_values(k, granted_at);
      publish(k);
      const auto published = monotonic_now();
      step_latency_.add(published - granted_at);
      // Input age from the first step granted on the source's time (within the margin and a
      // step of its sample's arrival): before, the run was catching up with a device that
      // started first (the run's warm-up steps, not timed).
      if (!caught_up_ && !clock_.empty())
        caught_up_ = granted_at - clock_.arrival_of(common::step_time(k, d_.s.step_ns)) <=
                     realtime_.input_margin_ns + d_.s.step_ns;
      if (caught_up_) input_age_.add(published - newest_arrival_);
      rt_.completed(k);
      // Now and then, and at once when samples came earlier than the clock said (a source
      // running ahead waits only the margin).
      if (k % clock_every == 0 || clock_.offset_ns() < clock_sent_ - clock_resend_ns) send_clock();
      // Four times a second, after the step's completion (off its path): the figures so far,
      // which a monitored run shows live.
      if (published - progress_sent_ >= progress_every_ns) {
        progress_sent_ = published;
        rt_.report_progress(summary_text());
      }
    }
    rt_.finish(summary_text());
  }

 private:
  static constexpr common::step_index clock_every = 100;
  static constexpr common::time_ns progress_every_ns = 250'000'000;
  common::time_ns progress_sent_ = 0;
  static constexpr common::time_ns clock_resend_ns = 20'000;

  void send_clock() {
    if (clock_.empty()) return;
    clock_sent_ = clock_.offset_ns();
    rt_.report_clock(clock_sent_, clock_.drift_ppm());
  }

  // Road: the measured profile is what the leading contacts see; a contact further back sees it
  // (x_front − x) / speed later, as the road component samples one profile at every contact.
  void set_contact_delays() {
    const auto& tyres = d_.contacts;
    double front = -1e300;
    for (const auto& t : tyres) front = std::max(front, t.x_m);
    for (const auto& t : tyres) {
      const auto delay = std::llround((front - t.x_m) / d_.s.speed_mps() * 1e9);
      contact_delay_.push_back(delay);
      contact_left_.push_back(t.y_m > 0);
      longest_delay_ = std::max<common::time_ns>(longest_delay_, delay);
    }
  }

  // The writer of the topic this kind stands in for.
  void create_writer() {
    if (spec_.kind == "floor")
      floors_.emplace(
          p_.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data));
    else if (spec_.kind == "road")
      wheels_.emplace(
          p_.create_writer<dds::wheel_input>(dds::topic::wheel_input, dds::qos_kind::data));
    else
      bodies_.emplace(p_.create_writer<dds::body_response>(
          spec_.beside_model ? dds::topic::measured_body : dds::topic::body_response,
          dds::qos_kind::data));
  }

  bool readers_matched() const {
    if (wheels_) return wheels_->matched() >= common::expected_wheel_readers(d_);
    if (floors_) return floors_->matched() >= common::expected_floor_readers(d_);
    // Beside the model only the evaluator reads the measurement.
    return bodies_->matched() >= (spec_.beside_model ? 1 : common::expected_body_readers(d_));
  }

  // The clock of a run with live sources starts once each has delivered its first sample.
  bool first_sample(common::time_ns give_up) {
    if (!resampler_.empty() || !history_.empty()) return true;
    sample_line s;
    switch (input_->next(0, s)) {
      case live_input::outcome::sample:
        pick_channels();
        push(s);
        spdlog::info("{}: {} delivers {} ({})", rt_.id(), spec_.source,
                     fmt::format("{}", fmt::join(pick_.names, ", ")),
                     road_.distance >= 0 ? "against distance"
                     : header_.has_time  ? "device time"
                                         : "arrival time");
        return true;
      case live_input::outcome::ended:
        throw common::input_error(rt_.id() + " (" + spec_.source + ")",
                                  input_->status().end_message + " before its first sample");
      default:
        if (monotonic_now() > give_up)
          throw runtime::run_failure(rt_.id() + ": no sample from " + spec_.source + " within " +
                                     seconds_text(realtime_.input_timeout_ns) +
                                     " (--input-timeout-s)");
        return false;
    }
  }

  void publish_probe() {
    if (wheels_) {
      dds::wheel_input probe = wheel_;
      probe.k = runtime::probe_step;
      wheels_->write(probe);
    } else if (floors_) {
      dds::floor_motion probe = floor_;
      probe.k = runtime::probe_step;
      floors_->write(probe);
    } else {
      dds::body_response probe = body_;
      probe.k = runtime::probe_step;
      bodies_->write(probe);
    }
  }

  // Step k's values (step_values) as the sample of this kind.
  void publish(common::step_index k) {
    const auto t = common::step_time(k, d_.s.step_ns);
    if (wheels_) {
      wheel_.k = k;
      wheel_.time_ns = t;
      wheels_->write(wheel_);
    } else if (floors_) {
      floor_.k = k;
      floor_.time_ns = t;
      floor_.z_ddot_mps2[0] = values_[0];
      floor_.displacement_valid = pick_.displacement;
      if (pick_.displacement) floor_.z_m[0] = values_[1], floor_.z_dot_mps[0] = values_[2];
      floors_->write(floor_);
    } else {
      body_.k = k;
      body_.time_ns = t;
      for (std::size_t j = 0; j < points_.size(); ++j) body_.acc_mps2[j] = values_[j];
      body_.seat_force_n[0] = force_channel_ ? values_[points_.size()] : 0.0;
      bodies_->write(body_);
    }
  }

  void pick_channels() {
    const auto status = input_->status();
    header_ = *status.header;
    const std::string where = rt_.id() + " (" + spec_.source + ")";
    if (spec_.kind == "road") {
      road_ = pick_road_channels(header_, spec_.target, where);
      pick_.names = road_.names;
      picked_.assign(4, 0.0);  // left, right, left rate, right rate
      return;
    }
    if (spec_.kind == "floor") {
      pick_ = pick_floor_channels(header_, spec_.target, spec_.column, where);
    } else {
      pick_ = pick_body_channels(header_, spec_.target, points_, where, spec_.channels);
      for (const auto& pt : points_) {
        const auto tilt = spec_.tilt_deg.find(pt);
        scale_.push_back(tilt == spec_.tilt_deg.end() ? 1.0
                                                      : 1.0 / std::cos(tilt->second * M_PI / 180));
      }
      const auto& ch = header_.channels;
      for (const auto& name : {spec_.target + ".seat.force_z", std::string("seat.force_z")})
        if (const auto it = std::find(ch.begin(), ch.end(), name); it != ch.end()) {
          pick_.index.push_back(static_cast<std::size_t>(it - ch.begin()));
          pick_.names.push_back(name);
          force_channel_ = true;
          break;
        }
    }
    picked_.resize(pick_.index.size());
  }

  void push(const sample_line& s) {
    newest_arrival_ = s.arrival;
    if (samples_++ == 0) first_time_ = s.time;
    // Device time on the step grid (t = 0 at the first sample), against the arrival.
    clock_.add(s.time - first_time_, s.arrival);
    if (spec_.kind == "road") {
      auto value = [&](int i) { return i < 0 ? 0.0 : s.values[static_cast<std::size_t>(i)]; };
      picked_ = {value(road_.left), value(road_.right), value(road_.left_rate),
                 value(road_.right_rate)};
      common::time_ns key = s.time;
      if (road_.distance >= 0) {
        // Against distance: the time the leading contacts reach it at the scenario's speed.
        const double dist = value(road_.distance);
        if (history_.empty()) first_distance_ = dist;
        key = std::llround((dist - first_distance_) / d_.s.speed_mps() * 1e9);
      }
      if (!history_.empty() && key <= history_.newest())
        throw runtime::run_failure(rt_.id() + ": " + spec_.source + " " + s.where.to_string() +
                                   ": " + (road_.distance >= 0 ? "distance" : "time") +
                                   " does not increase");
      history_.push(key, picked_);
      return;
    }
    for (std::size_t i = 0; i < pick_.index.size(); ++i)
      picked_[i] = s.values[pick_.index[i]] * (i < scale_.size() ? scale_[i] : 1.0);
    resampler_.push(s.time, picked_);
  }

  bool covered(common::step_index k) const {
    return spec_.kind == "road" ? history_.covers(common::step_time(k, d_.s.step_ns))
                                : resampler_.ready(k);
  }

  // Road: every contact's elevation and rate at step k into wheel_.
  void road_values(common::step_index k) {
    const auto t = common::step_time(k, d_.s.step_ns);
    const auto n = contact_delay_.size();
    wheel_.elevation_m.resize(n);
    wheel_.elevation_rate_mps.resize(n);
    auto elevation = [&](bool left, common::time_ns at) {
      const int channel = left ? road_.left : road_.right;
      return channel < 0 ? 0.0 : history_.at(at, left ? 0 : 1);
    };
    for (std::size_t i = 0; i < n; ++i) {
      const bool left = contact_left_[i];
      const auto at = t - contact_delay_[i];
      wheel_.elevation_m[i] = elevation(left, at);
      const int rate = left ? road_.left_rate : road_.right_rate;
      if (rate >= 0)
        wheel_.elevation_rate_mps[i] = history_.at(at, left ? 2 : 3);
      else  // backward difference over one step (level before the measurement began)
        wheel_.elevation_rate_mps[i] =
            (wheel_.elevation_m[i] - elevation(left, at - d_.s.step_ns)) /
            common::to_seconds(d_.s.step_ns);
    }
    history_.forget_before(t - longest_delay_ - d_.s.step_ns);
  }

  std::string at_step(common::step_index k) const {
    return rt_.id() + " at step " + std::to_string(k) +
           " (t = " + seconds_text(common::step_time(k, d_.s.step_ns)) + ")";
  }

  // Pulls samples until step k is covered or `deadline` passes; false on a timeout.
  bool fill_until(common::step_index k, common::time_ns deadline) {
    sample_line s;
    while (!covered(k)) {
      switch (input_->next(deadline, s)) {
        case live_input::outcome::sample:
          push(s);
          break;
        case live_input::outcome::ended:
          throw runtime::run_failure(at_step(k) + ": " + input_->status().end_message +
                                     " before the run's end");
        default:
          return false;
      }
    }
    return true;
  }

  void check_problems(common::step_index k) {
    // Every step: only the counter; the full status (header, problem texts) when it moved.
    if (input_->problem_count() == problems_seen_) return;
    const auto status = input_->status();
    const auto& c = status.counters;
    for (std::size_t i = reported_; i < status.problems.size(); ++i) {
      const auto& pr = status.problems[i];
      spdlog::warn("{}: {} {} {}: {} ('{}')", rt_.id(), spec_.source, pr.where.to_string(),
                   pr.kind == problem_kind::garbled ? "garbled" : "dropped", pr.reason, pr.text);
    }
    reported_ = status.problems.size();
    problems_seen_ = c.garbled + c.dropped;
    if (realtime_.max_garbled >= 0 && c.garbled > realtime_.max_garbled)
      throw runtime::run_failure(
          at_step(k) + ": " + std::to_string(c.garbled) + " garbled lines from " + spec_.source +
          ", more than --max-garbled " + std::to_string(realtime_.max_garbled) +
          (status.problems.empty() ? std::string()
                                   : " (first at " + status.problems.front().where.to_string() +
                                         ": " + status.problems.front().reason + ")"));
  }

  // Step k not covered when it was granted (late): waits as --late-input says. False when the
  // step holds the newest values instead (hold), true once its samples are in.
  bool await_late(common::step_index k, common::time_ns granted_at) {
    ++late_;
    const auto tolerance = granted_at + realtime_.tolerance_ns;
    switch (realtime_.late) {
      case common::late_input::hold:
        if (!fill_until(k, tolerance)) {
          if (monotonic_now() - newest_arrival_ > realtime_.input_timeout_ns)
            throw runtime::run_failure(at_step(k) + ": " + spec_.source + " was silent for " +
                                       seconds_text(realtime_.input_timeout_ns) +
                                       " (--input-timeout-s)");
          ++held_;
          if (spec_.kind != "road") values_ = resampler_.newest();  // the road keeps wheel_
          return false;
        }
        break;
      case common::late_input::fail:
        if (!fill_until(k, tolerance))
          throw runtime::run_failure(at_step(k) + ": no sample from " + spec_.source +
                                     " by the step's deadline (--late-input fail)");
        break;
      default:
        if (!fill_until(k, granted_at + realtime_.input_timeout_ns))
          throw runtime::run_failure(at_step(k) + ": " + spec_.source + " was silent for " +
                                     seconds_text(realtime_.input_timeout_ns) +
                                     " (--input-timeout-s)");
    }
    return true;
  }

  void step_values(common::step_index k, common::time_ns granted_at) {
    check_problems(k);
    if (!fill_until(k, granted_at) && !await_late(k, granted_at)) return;
    if (spec_.kind == "road")
      road_values(k);
    else
      resampler_.at(k, values_);
    if ((resampler_.resampled() || history_.interpolated()) && !resample_noted_) {
      resample_noted_ = true;
      spdlog::warn(
          "{}: {} delivers at {:.3f} Hz ({}), the run steps at {:g} Hz: its samples are "
          "interpolated linearly onto the run's steps",
          rt_.id(), spec_.source, input_->status().measured_rate_hz,
          header_.has_time ? "device time" : "arrival time",
          1e9 / static_cast<double>(d_.s.step_ns));
    }
  }

  std::string summary_text() const {
    const auto status = input_->status();
    config::SensorSummary s;
    s.set_component(rt_.id());
    s.set_kind(spec_.kind);
    s.set_target(spec_.target);
    s.set_source(spec_.source);
    for (const auto& n : pick_.names) s.add_channels(n);
    s.set_device_time(header_.has_time && road_.distance < 0);
    runtime::fill_latency(*s.mutable_step_latency(), step_latency_);
    runtime::fill_latency(*s.mutable_input_age(), input_age_);
    s.set_lines_received(status.counters.received);
    s.set_lines_garbled(status.counters.garbled);
    s.set_lines_dropped(status.counters.dropped);
    s.set_datagrams(status.counters.datagrams);
    s.set_late_steps(late_);
    s.set_held_steps(held_);
    s.set_measured_rate_hz(status.measured_rate_hz);
    s.set_resampled(resampler_.resampled() || history_.interpolated());
    s.set_drift_ppm(clock_.drift_ppm());
    for (const auto& pr : status.problems) s.add_problems(pr.where.to_string() + ": " + pr.reason);
    std::string text;
    google::protobuf::TextFormat::Printer printer;
    printer.SetSingleLineMode(true);
    printer.PrintToString(s, &text);
    return text;
  }

  dds::participant& p_;
  runtime::component_runtime& rt_;
  const common::distributed_setup& d_;
  const common::sensor_spec& spec_;
  const common::realtime_setup& realtime_;
  std::optional<live_input> input_;
  std::vector<std::string> points_;
  stream_header header_;
  channel_pick pick_;
  bool force_channel_ = false;
  road_channels road_;
  sample_history history_;
  std::vector<common::time_ns> contact_delay_;
  std::vector<bool> contact_left_;
  common::time_ns longest_delay_ = 0;
  double first_distance_ = 0;
  dds::wheel_input wheel_;
  bool resample_noted_ = false;
  std::vector<double> picked_, values_;
  std::vector<double> scale_;  // body: per point, 1 / cos(tilt)
  step_resampler resampler_;
  common::time_ns newest_arrival_ = 0;
  common::time_ns first_time_ = 0;
  bool caught_up_ = false;
  source_clock clock_;
  common::time_ns clock_sent_ = 0;
  std::int64_t samples_ = 0, late_ = 0, held_ = 0, problems_seen_ = 0;
  std::size_t reported_ = 0;
  runtime::step_latency step_latency_, input_age_;
  dds::floor_motion floor_;
  dds::body_response body_;
  // The one writer of this kind (declared last: they go before what they publish).
  std::optional<dds::writer<dds::floor_motion>> floors_;
  std::optional<dds::writer<dds::body_response>> bodies_;
  std::optional<dds::writer<dds::wheel_input>> wheels_;
};

}  // namespace

component::component_body sensor_component(const component::component_options& o) {
  if (!o.csv.empty()) {
    if (o.seat.empty()) throw common::input_error("component sensor", "--csv needs --seat ID");
    return [o](dds::participant& p, runtime::component_runtime& rt,
               const common::distributed_setup& d) { run_floor_sensor(p, rt, d, o); };
  }
  return
      [o](dds::participant& p, runtime::component_runtime& rt, const common::distributed_setup& d) {
        const auto* spec = common::find_sensor(d, rt.id());
        if (!spec)
          throw common::input_error("component sensor",
                                    "the run has no sensor '" + rt.id() +
                                        "': give --csv FILE --seat ID, or the id of a --sensor");
        live_sensor(p, rt, d, *spec).run();
      };
}

}  // namespace busride::sensors
