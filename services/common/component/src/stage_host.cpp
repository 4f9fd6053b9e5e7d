#include "busride/component/stage_host.hpp"

#include <algorithm>
#include <optional>
#include <span>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"

namespace busride::component {
namespace {

namespace st = ::busride::stage;

// An input port on its DDS topic: the values of a step in the port's layout once every item of
// the port has that step.
class port_reader {
 public:
  virtual ~port_reader() = default;
  virtual void drain() = 0;
  virtual int matched() const = 0;
  virtual bool has(common::step_index k) const = 0;
  virtual void values(common::step_index k, std::span<double> out) const = 0;
  virtual void release_before(common::step_index k) = 0;
};

// The items of a port as the topic keys them: its seats, or "" for a topic without seats.
std::vector<std::string> keys_of(const st::port& port) {
  return port.per_seat ? port.seats : std::vector<std::string>{""};
}

// `gather(value, item)` writes one item's signals from the inbox's value of a step.
template <class T, class V, class Gather>
class topic_reader final : public port_reader {
 public:
  topic_reader(runtime::subscription<T, V> sub, const st::port& port, Gather gather)
      : sub_(std::move(sub)),
        keys_(keys_of(port)),
        width_(port.signals.size()),
        gather_(std::move(gather)) {}
  void drain() override { sub_.drain(); }
  int matched() const override { return sub_.matched(); }
  bool has(common::step_index k) const override {
    return std::all_of(keys_.begin(), keys_.end(),
                       [&](const std::string& key) { return sub_.inbox().has(key, k); });
  }
  void values(common::step_index k, std::span<double> out) const override {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      gather_(sub_.inbox().at(keys_[i], k), out.subspan(i * width_, width_));
  }
  void release_before(common::step_index k) override { sub_.inbox().release_before(k); }

 private:
  runtime::subscription<T, V> sub_;
  std::vector<std::string> keys_;
  std::size_t width_;
  Gather gather_;
};

template <class T, class V, class Gather>
std::unique_ptr<port_reader> make_reader(runtime::subscription<T, V> sub, const st::port& port,
                                         Gather gather) {
  return std::make_unique<topic_reader<T, V, Gather>>(std::move(sub), port, std::move(gather));
}

// Where each signal of `port` sits among a topic's `all` signals; throws naming the port.
std::vector<std::size_t> pick(const st::port& port, const std::vector<std::string>& all,
                              const std::string& stage_kind) {
  std::vector<std::size_t> at;
  for (const auto& s : port.signals) {
    const auto it = std::find(all.begin(), all.end(), s);
    if (it == all.end())
      throw std::invalid_argument(stage_kind + ": input '" + port.topic + "' asks for '" + s +
                                  "', which the topic does not carry");
    at.push_back(static_cast<std::size_t>(it - all.begin()));
  }
  return at;
}

// How many participants write or read a topic in this run (run_setup.hpp).
int expected_writers(std::string_view topic, const common::distributed_setup& d) {
  if (topic == st::topic::floor_motion) return common::expected_floor_writers(d);
  if (topic == st::topic::body_response) return common::expected_body_writers(d);
  if (topic == st::topic::measured_body) return static_cast<int>(common::measured_seats(d).size());
  return 1;  // wheel_input: the road or a road sensor; seat_force: the occupant
}

int expected_readers(std::string_view topic, const common::distributed_setup& d) {
  if (topic == st::topic::wheel_input) return common::expected_wheel_readers(d);
  if (topic == st::topic::floor_motion) return common::expected_floor_readers(d);
  if (topic == st::topic::body_response) return common::expected_body_readers(d);
  return 1;  // seat_force: the vehicle
}

std::unique_ptr<port_reader> subscribe(dds::participant& p, const std::string& run,
                                       const common::distributed_setup& d, const st::port& port,
                                       const std::string& stage_kind) {
  const auto& topic = port.topic;
  if (topic == st::topic::wheel_input) {
    runtime::subscription<dds::wheel_input> sub(p, dds::topic::wheel_input, run,
                                                wheel_steps_filer(d.s.step_ns));
    const auto contacts = port.signals.size() / 2;
    return make_reader(std::move(sub), port, [contacts](const dds::wheel_input& w, auto out) {
      if (w.elevation_m.size() != contacts || w.elevation_rate_mps.size() != contacts)
        throw common::input_error("WheelInput step " + std::to_string(w.k),
                                  "has " + std::to_string(w.elevation_m.size()) +
                                      " contacts, the vehicle has " + std::to_string(contacts));
      std::copy(w.elevation_m.begin(), w.elevation_m.end(), out.begin());
      std::copy(w.elevation_rate_mps.begin(), w.elevation_rate_mps.end(),
                out.begin() + static_cast<std::ptrdiff_t>(contacts));
    });
  }
  if (topic == st::topic::floor_motion) {
    runtime::subscription<dds::floor_motion, seat_floor> sub(
        p, dds::topic::floor_motion, run,
        [](dds::floor_motion& f, auto& in) { file_seats(f, in); });
    return make_reader(
        std::move(sub), port,
        [at = pick(port, st::floor_motion_signals(), stage_kind)](const seat_floor& f, auto out) {
          const double all[] = {f.z_m, f.z_dot_mps, f.z_ddot_mps2, f.x_ddot_mps2, f.y_ddot_mps2};
          for (std::size_t j = 0; j < at.size(); ++j) out[j] = all[at[j]];
        });
  }
  if (topic == st::topic::body_response || topic == st::topic::measured_body) {
    runtime::subscription<dds::body_response, seat_body> sub(
        p,
        topic == st::topic::body_response ? dds::topic::body_response : dds::topic::measured_body,
        run, body_filer(port.signals));
    return make_reader(std::move(sub), port, [](const seat_body& b, auto out) {
      std::copy(b.acc_mps2.begin(), b.acc_mps2.end(), out.begin());
    });
  }
  if (topic == st::topic::seat_force) {
    runtime::subscription<dds::seat_force, double> sub(
        p, dds::topic::seat_force, run, [](dds::seat_force& f, auto& in) { file_seats(f, in); });
    // The topic's force pushes the floor down; the stages take it positive up.
    return make_reader(std::move(sub), port, [](double f, auto out) { out[0] = -f; });
  }
  throw std::invalid_argument(stage_kind + ": input topic '" + topic + "' has no DDS topic");
}

// An output port on its DDS topic, a batch of steps per sample.
class port_writer {
 public:
  virtual ~port_writer() = default;
  virtual int matched() const = 0;
  virtual void probe() = 0;  // one probe sample, made once (a reader takes all as the same)
  // Adds step k's values of the items it publishes.
  virtual void add(common::step_index k) = 0;
  virtual common::step_index steps() const = 0;
  virtual void write() = 0;  // what it holds, if anything
};

// `fill(sample, slot)` puts the stage's latest values into step slot `slot` of the sample, after
// `add_step(sample, k)` made room for it.
template <class T, class AddStep, class Fill>
class topic_writer final : public port_writer {
 public:
  topic_writer(dds::writer<T> out, T sample, AddStep add_step, Fill fill)
      : out_(std::move(out)),
        probe_(sample),
        sample_(std::move(sample)),
        add_step_(std::move(add_step)),
        fill_(std::move(fill)) {
    probe_.k = runtime::probe_step;
    if constexpr (requires { sample_.steps; }) clear_steps(sample_);
  }
  int matched() const override { return out_.matched(); }
  void probe() override { out_.write(probe_); }
  void add(common::step_index k) override { fill_(sample_, add_step_(sample_, k)); }
  common::step_index steps() const override {
    if constexpr (requires { sample_.steps; })
      return sample_.steps;
    else
      return 1;
  }
  void write() override {
    if constexpr (requires { sample_.steps; })
      write_steps(out_, sample_);
    else
      out_.write(sample_);
  }

 private:
  dds::writer<T> out_;
  T probe_;
  T sample_;
  AddStep add_step_;
  Fill fill_;
};

template <class T, class AddStep, class Fill>
std::unique_ptr<port_writer> make_writer(dds::writer<T> out, T sample, AddStep add_step,
                                         Fill fill) {
  return std::make_unique<topic_writer<T, AddStep, Fill>>(std::move(out), std::move(sample),
                                                          std::move(add_step), std::move(fill));
}

// Index in `all` of each of `items` (a flow's seats among its port's); throws naming both.
std::vector<std::size_t> slots_of(const std::vector<std::string>& items,
                                  const std::vector<std::string>& all, const std::string& what) {
  std::vector<std::size_t> at;
  for (const auto& item : items) {
    const auto it = std::find(all.begin(), all.end(), item);
    if (it == all.end()) throw std::invalid_argument(what + ": no seat '" + item + "'");
    at.push_back(static_cast<std::size_t>(it - all.begin()));
  }
  return at;
}

std::unique_ptr<port_writer> publish(dds::participant& p, const std::string& run,
                                     const common::distributed_setup& d, const st::stage& s,
                                     const output_flow& flow) {
  const auto port_index = st::output_port(s, flow.topic);
  const auto& port = s.outputs()[port_index];
  const auto items = flow.items.empty() ? port.seats : flow.items;
  const auto what = std::string(s.kind()) + " output '" + flow.topic + "'";
  const auto step_ns = d.s.step_ns;
  const auto out = [&s, port_index] { return s.output(port_index); };
  if (flow.topic == st::topic::wheel_input) {
    const auto n = port.signals.size() / 2;  // contacts
    dds::wheel_input sample;
    sample.run = run;
    return make_writer(
        p.create_writer<dds::wheel_input>(dds::topic::wheel_input, dds::qos_kind::data),
        std::move(sample),
        [step_ns, n](dds::wheel_input& w, common::step_index k) {
          return add_step(w, k, step_ns, n) * n;
        },
        [out, n](dds::wheel_input& w, std::size_t at) {
          const auto u = out();
          const auto to = static_cast<std::ptrdiff_t>(at);
          std::copy(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(n),
                    w.elevation_m.begin() + to);
          std::copy(u.begin() + static_cast<std::ptrdiff_t>(n), u.end(),
                    w.elevation_rate_mps.begin() + to);
        });
  }
  const auto slots = slots_of(items, port.seats, what);
  const auto width = port.signals.size();
  if (flow.topic == st::topic::floor_motion) {
    if (port.signals != st::floor_motion_signals())
      throw std::invalid_argument(what + ": signals other than stage::floor_motion_signals()");
    return make_writer(
        p.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data),
        floor_sample(run, flow.source, items, true),
        [step_ns, n = items.size()](dds::floor_motion& f, common::step_index k) {
          return add_step(f, k, step_ns) * n;
        },
        [out, slots, width](dds::floor_motion& f, std::size_t at) {
          const auto y = out();
          for (std::size_t slot = 0; slot < slots.size(); ++slot) {
            const auto v = y.subspan(slots[slot] * width, width);
            f.z_m[at + slot] = v[0];
            f.z_dot_mps[at + slot] = v[1];
            f.z_ddot_mps2[at + slot] = v[2];
            f.x_ddot_mps2[at + slot] = v[3];
            f.y_ddot_mps2[at + slot] = v[4];
          }
        });
  }
  if (flow.topic == st::topic::body_response) {
    // BodyResponse also carries each seat's force on the floor (positive up), for the time series
    // and body sinks: from the stage's seat_force port where it has one.
    std::optional<std::size_t> force_port;
    for (std::size_t i = 0; i < s.outputs().size(); ++i)
      if (s.outputs()[i].topic == st::topic::seat_force) force_port = i;
    const auto points = port.signals;
    return make_writer(
        p.create_writer<dds::body_response>(dds::topic::body_response, dds::qos_kind::data),
        body_sample(run, flow.source, points, items),
        [step_ns](dds::body_response& b, common::step_index k) {
          return add_step(b, k, step_ns, false);
        },
        [out, &s, force_port, slots, width](dds::body_response& b, std::size_t step) {
          const auto acc = out();
          const auto n = slots.size();
          for (std::size_t slot = 0; slot < n; ++slot) {
            const auto v = step * n + slot;
            std::copy_n(acc.begin() + static_cast<std::ptrdiff_t>(slots[slot] * width), width,
                        b.acc_mps2.begin() + static_cast<std::ptrdiff_t>(v * width));
            if (force_port) b.seat_force_n[v] = s.output(*force_port)[slots[slot]];
          }
        });
  }
  if (flow.topic == st::topic::seat_force) {
    return make_writer(
        p.create_writer<dds::seat_force>(dds::topic::seat_force, dds::qos_kind::data),
        force_sample(run, items),
        [step_ns](dds::seat_force& f, common::step_index k) {
          f.k = k;
          f.time_ns = common::step_time(k, step_ns);
          return std::size_t{0};
        },
        [out, slots](dds::seat_force& f, std::size_t) {
          const auto force = out();
          // The topic's force pushes the floor down; the stage's is positive up.
          for (std::size_t slot = 0; slot < slots.size(); ++slot)
            f.force_n[slot] = -force[slots[slot]];
        });
  }
  throw std::invalid_argument(what + " has no DDS topic");
}

// The values a step hands to one input port, kept from step to step.
struct input_buffer {
  std::vector<double> begin, end;
};

}  // namespace

void run_stage(dds::participant& p, runtime::component_runtime& rt,
               const common::distributed_setup& d, stage_process process) {
  auto& s = *process.stage;
  const std::string kind(s.kind());
  const auto steps = d.s.steps();

  std::vector<std::unique_ptr<port_reader>> readers;
  std::vector<input_buffer> buffers;
  for (const auto& port : s.inputs()) {
    readers.push_back(subscribe(p, rt.run(), d, port, kind));
    buffers.push_back({std::vector<double>(port.size(), 0.0), std::vector<double>(port.size())});
  }
  std::vector<std::unique_ptr<port_writer>> writers;
  for (const auto& flow : process.outputs) writers.push_back(publish(p, rt.run(), d, s, flow));
  std::optional<dds::writer<dds::metric>> metrics;
  if (process.publishes_metrics)
    metrics.emplace(p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control));
  rt.add_drain([&] {
    for (auto& r : readers) r->drain();
  });

  const auto& inputs = s.inputs();
  rt.start(
      [&] {
        for (std::size_t i = 0; i < writers.size(); ++i)
          if (writers[i]->matched() < expected_readers(process.outputs[i].topic, d)) return false;
        for (std::size_t i = 0; i < readers.size(); ++i)
          if (readers[i]->matched() < expected_writers(inputs[i].topic, d)) return false;
        return !metrics || metrics->matched() >= 1;
      },
      [&] {
        return std::all_of(readers.begin(), readers.end(),
                           [](const auto& r) { return r->has(runtime::probe_step); });
      },
      [&] {
        for (auto& w : writers) w->probe();
        if (metrics) {
          dds::metric probe;
          probe.run = rt.run();
          probe.name = probe_metric_name;
          metrics->write(probe);
        }
      },
      runtime::grant_policy(d.grant_window, steps));
  if (process.lead > 0) rt.set_lead(process.lead);

  // Which steps of an input port a step needs: k for what is sampled at the step's end, k − 1 for
  // a feedback held over the step (none at step 0, where the stages' feedback is not yet made),
  // both for a first-order hold.
  const auto needs = [&](std::size_t i, common::step_index k) {
    switch (inputs[i].input_hold) {
      case st::hold::sample:
        return readers[i]->has(k);
      case st::hold::zero_order:
        return k == 0 || readers[i]->has(k - 1);
      case st::hold::first_order:
        return readers[i]->has(k) && (k == 0 || readers[i]->has(k - 1));
    }
    return false;
  };
  std::vector<st::input_values> in(inputs.size());
  const auto gather = [&](common::step_index k) {
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& b = buffers[i];
      const auto hold = inputs[i].input_hold;
      if (hold == st::hold::zero_order) {
        if (k > 0) readers[i]->values(k - 1, b.begin);
        in[i] = {b.begin, {}};
        continue;
      }
      readers[i]->values(k, b.end);
      if (hold == st::hold::first_order && k > 0)
        readers[i]->values(k - 1, b.begin);
      else
        b.begin = b.end;
      in[i] = {b.begin, b.end};
    }
  };
  const auto emit = [&](common::step_index k, bool before_report) {
    for (std::size_t i = 0; i < writers.size(); ++i) {
      if (process.outputs[i].before_report != before_report) continue;
      writers[i]->add(k);
      if (writers[i]->steps() >= process.outputs[i].batch) writers[i]->write();
    }
  };

  rt.run_steps(
      0, steps,
      [&](common::step_index k) {
        if (rt.granted() < k) return false;
        for (std::size_t i = 0; i < readers.size(); ++i)
          if (!needs(i, k)) return false;
        return true;
      },
      [&](common::step_index k) {
        gather(k);
        if (k == 0)
          s.initialize(0, in);
        else
          s.do_step(common::step_time(k - 1, d.s.step_ns),
                    common::step_time(k, d.s.step_ns) - common::step_time(k - 1, d.s.step_ns), in);
        emit(k, true);
        rt.completed(k);
        emit(k, false);
        for (std::size_t i = 0; i < readers.size(); ++i)
          readers[i]->release_before(inputs[i].input_hold == st::hold::sample ? k + 1 : k);
      },
      [&] {
        for (std::size_t i = 0; i < writers.size(); ++i)
          if (process.outputs[i].flush_before_wait) writers[i]->write();
      },
      [&](common::step_index k) {
        std::string what;
        for (std::size_t i = 0; i < readers.size(); ++i) {
          if (!what.empty()) what += " and ";
          const auto at = inputs[i].input_hold == st::hold::zero_order ? k - 1 : k;
          what += inputs[i].topic + " " + std::to_string(at) +
                  (inputs[i].per_seat ? " of every seat" : "");
        }
        return what.empty() ? "the grant of step " + std::to_string(k) : what;
      });
  for (auto& w : writers) w->write();

  if (!metrics) {
    rt.finish();
    return;
  }
  std::vector<st::metric_row> rated;
  try {
    rated = s.finish();
  } catch (const std::exception& e) {
    throw runtime::run_failure(kind + ": " + e.what());
  }
  dds::metric m;
  m.run = rt.run();
  m.scenario = d.s.id;
  for (const auto& r : rated) {
    m.seat = r.seat;
    m.point = r.point;
    m.name = r.metric;
    m.unit = r.unit;
    m.value = r.value;
    metrics->write(m);
  }
  // No wait for acknowledgements here (a heartbeat period: 55 ms on Fast DDS, 113 ms on Cyclone,
  // issue 9): the writer is reliable and this process lives on until the shutdown grant, which
  // the orchestrator sends only once it holds as many metrics as `finish` tells it.
  rt.finish(std::to_string(rated.size()));
}

}  // namespace busride::component
