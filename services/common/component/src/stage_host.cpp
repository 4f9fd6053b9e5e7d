#include "busride/component/stage_host.hpp"

#include <algorithm>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/stage/stage_chain.hpp"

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

// The key under which the topic files item `i` of a port: its seat, or "" without seats.
std::string key_of(const st::port& port, std::size_t item) {
  return port.per_seat ? port.seats.at(item) : std::string();
}

// `gather(value, item)` writes one item's signals from the inbox's value of a step. Two ports may
// read one subscription (the evaluator's body points and the floor relayed with them): the
// first drains it.
template <class T, class V, class Gather>
class topic_reader final : public port_reader {
 public:
  // `items`: the port's items it reads (the others come from a stage beside it).
  topic_reader(std::shared_ptr<runtime::subscription<T, V>> sub, bool drains, const st::port& port,
               const std::vector<std::size_t>& items, Gather gather)
      : sub_(std::move(sub)),
        drains_(drains),
        items_(items),
        width_(port.signals.size()),
        gather_(std::move(gather)) {
    for (const auto item : items_) keys_.push_back(key_of(port, item));
  }
  void drain() override {
    if (drains_) sub_->drain();
  }
  int matched() const override { return sub_->matched(); }
  bool has(common::step_index k) const override {
    return std::all_of(keys_.begin(), keys_.end(),
                       [&](const std::string& key) { return sub_->inbox().has(key, k); });
  }
  void values(common::step_index k, std::span<double> out) const override {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      gather_(sub_->inbox().at(keys_[i], k), out.subspan(items_[i] * width_, width_));
  }
  void release_before(common::step_index k) override { sub_->inbox().release_before(k); }
  const std::shared_ptr<runtime::subscription<T, V>>& subscription() const { return sub_; }

 private:
  std::shared_ptr<runtime::subscription<T, V>> sub_;
  bool drains_;
  std::vector<std::size_t> items_;
  std::vector<std::string> keys_;
  std::size_t width_;
  Gather gather_;
};

template <class T, class V, class Gather>
std::unique_ptr<port_reader> make_reader(runtime::subscription<T, V> sub, const st::port& port,
                                         const std::vector<std::size_t>& items, Gather gather) {
  return std::make_unique<topic_reader<T, V, Gather>>(
      std::make_shared<runtime::subscription<T, V>>(std::move(sub)), true, port, items,
      std::move(gather));
}

// Where each signal of `port` sits among a topic's `all` signals; throws naming the port.
std::vector<std::size_t> pick(const std::vector<std::string>& signals,
                              const std::vector<std::string>& all, const std::string& what) {
  std::vector<std::size_t> at;
  for (const auto& s : signals) {
    const auto it = std::find(all.begin(), all.end(), s);
    if (it == all.end())
      throw std::invalid_argument(what + " asks for '" + s + "', which the topic does not carry");
    at.push_back(static_cast<std::size_t>(it - all.begin()));
  }
  return at;
}

// How many writers a reader of `process` must match, and readers a writer (run_setup.hpp): those
// of other processes (a stage beside it hands its values over directly).
int expected_writers(std::string_view topic, const common::distributed_setup& d,
                     const std::string& process) {
  if (topic == st::topic::floor_motion) return common::expected_floor_writers(d, process);
  if (topic == st::topic::body_response) return common::expected_body_writers(d, process);
  if (topic == st::topic::measured_body) return static_cast<int>(common::measured_seats(d).size());
  return 1;  // wheel_input: the road or a road sensor; seat_force: the occupant
}

int expected_readers(std::string_view topic, const common::distributed_setup& d,
                     const std::string& process) {
  if (topic == st::topic::wheel_input) return common::expected_wheel_readers(d, process);
  if (topic == st::topic::floor_motion) return common::expected_floor_readers(d, process);
  if (topic == st::topic::body_response) return common::expected_body_readers(d, process);
  if (topic == st::topic::seat_force) return common::expected_force_readers(d, process);
  return 1;
}

// A body response's points, in the port's order (body_filer puts them so).
struct gather_body {
  void operator()(const seat_body& b, std::span<double> out) const {
    std::copy(b.acc_mps2.begin(), b.acc_mps2.end(), out.begin());
  }
};
using body_subscription = runtime::subscription<dds::body_response, seat_body>;
using body_reader = topic_reader<dds::body_response, seat_body, gather_body>;

// The floor values BodyResponse floor_acc_mps2 carries per seat, in its order.
const std::vector<std::string>& relayed_floor_signals() {
  static const std::vector<std::string> signals{"acc_x", "acc_y", "acc_z"};
  return signals;
}

// The floor a sink rates, relayed in the body-response batches of the occupant it drove
// (common::floor_relayed): read from the body port's own subscription.
std::unique_ptr<port_reader> relayed_floor_reader(std::shared_ptr<body_subscription> bodies,
                                                  const st::port& port,
                                                  const std::string& stage_kind) {
  const auto at = pick(port.signals, relayed_floor_signals(),
                       stage_kind + ": the floor relayed with the body responses");
  std::vector<std::size_t> items(port.items());
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = i;
  auto gather = [at](const seat_body& b, std::span<double> out) {
    if (!b.has_floor)
      throw runtime::run_failure("the body response carries no floor acceleration to rate");
    for (std::size_t j = 0; j < at.size(); ++j) out[j] = b.floor_acc_mps2[at[j]];
  };
  return std::make_unique<topic_reader<dds::body_response, seat_body, decltype(gather)>>(
      std::move(bodies), false, port, items, std::move(gather));
}

std::unique_ptr<port_reader> subscribe(dds::participant& p, const std::string& run,
                                       const common::distributed_setup& d, const st::port& port,
                                       const std::vector<std::size_t>& items,
                                       const std::string& stage_kind) {
  const auto& topic = port.topic;
  if (topic == st::topic::wheel_input) {
    runtime::subscription<dds::wheel_input> sub(p, dds::topic::wheel_input, run,
                                                wheel_steps_filer(d.s.step_ns));
    const auto contacts = port.signals.size() / 2;
    return make_reader(
        std::move(sub), port, items, [contacts](const dds::wheel_input& w, auto out) {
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
        std::move(sub), port, items,
        [at = pick(port.signals, st::floor_motion_signals(),
                   stage_kind + ": input '" + port.topic + "'")](const seat_floor& f, auto out) {
          const double all[] = {f.z_m, f.z_dot_mps, f.z_ddot_mps2, f.x_ddot_mps2, f.y_ddot_mps2};
          for (std::size_t j = 0; j < at.size(); ++j) out[j] = all[at[j]];
        });
  }
  if (topic == st::topic::body_response || topic == st::topic::measured_body) {
    runtime::subscription<dds::body_response, seat_body> sub(
        p,
        topic == st::topic::body_response ? dds::topic::body_response : dds::topic::measured_body,
        run, body_filer(port.signals));
    return make_reader(std::move(sub), port, items, gather_body{});
  }
  if (topic == st::topic::seat_force) {
    runtime::subscription<dds::seat_force, double> sub(
        p, dds::topic::seat_force, run, [](dds::seat_force& f, auto& in) { file_seats(f, in); });
    // The topic's force pushes the floor down; the stages take it positive up.
    return make_reader(std::move(sub), port, items, [](double f, auto out) { out[0] = -f; });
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
  // Room for `steps` steps in its sample before the run (a batch that fills further under load
  // then allocates nothing).
  virtual void reserve(common::step_index steps) = 0;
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
  void add(common::step_index k) override {
    fill_(sample_, add_step_(sample_, k));
    pending_ = true;
  }
  void reserve(common::step_index steps) override {
    if constexpr (requires { sample_.steps; }) {
      for (common::step_index k = 0; k < steps; ++k) add_step_(sample_, k);
      clear_steps(sample_);
    }
  }
  common::step_index steps() const override {
    if constexpr (requires { sample_.steps; })
      return sample_.steps;
    else
      return pending_ ? 1 : 0;
  }
  void write() override {
    if constexpr (requires { sample_.steps; }) {
      write_steps(out_, sample_);
    } else if (pending_) {  // a sample of one step: written once
      out_.write(sample_);
    }
    pending_ = false;
  }

 private:
  dds::writer<T> out_;
  T probe_;
  T sample_;
  bool pending_ = false;  // a step was added since the last write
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

// A stage's floor input at the step's end (stage::floor_motion_signals per seat), or none.
using floor_source = std::function<std::span<const double>()>;

std::unique_ptr<port_writer> publish(dds::participant& p, const std::string& run,
                                     const common::distributed_setup& d, const st::stage& s,
                                     const output_flow& flow, const floor_source& floor) {
  const auto port_index = st::output_port(s, flow.topic);
  const auto& port = s.outputs()[port_index];
  const auto items = flow.items.value_or(port.seats);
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
    const bool with_floor = static_cast<bool>(floor);
    return make_writer(
        p.create_writer<dds::body_response>(dds::topic::body_response, dds::qos_kind::data),
        body_sample(run, flow.source, points, items, with_floor),
        [step_ns, with_floor](dds::body_response& b, common::step_index k) {
          return add_step(b, k, step_ns, with_floor);
        },
        [out, &s, force_port, slots, width, floor,
         relay_at = pick(relayed_floor_signals(), st::floor_motion_signals(), what),
         floor_width = st::floor_motion_signals().size()](dds::body_response& b, std::size_t step) {
          const auto acc = out();
          const auto n = slots.size();
          // The floor input holds stage::floor_motion_signals() per seat of the port.
          const auto floor_values = floor ? floor() : std::span<const double>{};
          for (std::size_t slot = 0; slot < n; ++slot) {
            const auto v = step * n + slot;
            std::copy_n(acc.begin() + static_cast<std::ptrdiff_t>(slots[slot] * width), width,
                        b.acc_mps2.begin() + static_cast<std::ptrdiff_t>(v * width));
            if (force_port) b.seat_force_n[v] = s.output(*force_port)[slots[slot]];
            if (floor) {
              const auto f = floor_values.subspan(slots[slot] * floor_width, floor_width);
              for (std::size_t a = 0; a < relay_at.size(); ++a)
                b.floor_acc_mps2[relay_at.size() * v + a] = f[relay_at[a]];
            }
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

// An input of the process: a stage's input port that no stage beside it produces, read from DDS,
// with the values a step hands it, kept from step to step.
struct external_input {
  std::size_t stage, port;
  const st::port* declared;
  std::string writers_of;  // the topic whose writers its reader matches
  std::unique_ptr<port_reader> reader;
  std::vector<double> begin, end;
};

// An output flow of one of the stages.
struct flow_writer {
  output_flow flow;
  std::unique_ptr<port_writer> writer;
};

}  // namespace

void run_stage(dds::participant& p, runtime::component_runtime& rt,
               const common::distributed_setup& d, stage_process process) {
  std::vector<stage_process> one;
  one.push_back(std::move(process));
  run_stages(p, rt, d, std::move(one));
}

void run_stages(dds::participant& p, runtime::component_runtime& rt,
                const common::distributed_setup& d, std::vector<stage_process> processes) {
  const auto steps = d.s.steps();
  const auto step_ns = d.s.step_ns;
  // Only a process of one source may lead the grant: a stage that follows its inputs may not.
  const auto lead = processes.size() == 1 ? processes[0].lead : 0;
  bool publishes_metrics = false;
  std::vector<std::string> kinds;
  std::vector<std::vector<std::string>> topics;                  // per stage, per input port ...
  std::vector<std::vector<std::vector<std::string>>> item_keys;  // ... and its items' seats
  std::vector<output_flow> flows;
  std::vector<std::size_t> flow_stage;
  std::vector<std::unique_ptr<st::stage>> stages;
  for (auto& process : processes) {
    kinds.emplace_back(process.stage->kind());
    topics.emplace_back();
    item_keys.emplace_back();
    for (const auto& in : process.stage->inputs()) {
      topics.back().push_back(in.topic);
      item_keys.back().emplace_back();
      for (std::size_t item = 0; item < in.items(); ++item)
        item_keys.back().back().push_back(key_of(in, item));
    }
    for (auto& f : process.outputs) {
      flows.push_back(std::move(f));
      flow_stage.push_back(stages.size());
    }
    publishes_metrics = publishes_metrics || process.publishes_metrics;
    stages.push_back(std::move(process.stage));
  }
  // Co-located stages hand each other their values in the chain (the same holds as in
  // `busride simulate`); what no stage beside them produces comes over DDS.
  st::stage_chain chain(std::move(stages), [&](std::size_t c, std::size_t i, std::size_t item) {
    return !common::internal_input(d, kinds[c], topics[c][i], item_keys[c][i][item]);
  });
  const auto process = common::process_of(d, kinds.front());

  std::vector<external_input> inputs;
  for (std::size_t c = 0; c < chain.size(); ++c)
    for (std::size_t i = 0; i < chain.at(c).inputs().size(); ++i) {
      if (!chain.external(c, i)) continue;
      const auto& port = chain.at(c).inputs()[i];
      std::vector<std::size_t> items;  // the ones no stage beside it gives
      for (std::size_t item = 0; item < port.items(); ++item)
        if (!common::internal_input(d, kinds[c], port.topic, key_of(port, item)))
          items.push_back(item);
      std::unique_ptr<port_reader> reader;
      std::string writers_of = port.topic;
      if (kinds[c] == "evaluator" && port.topic == st::topic::floor_motion &&
          common::floor_relayed(d)) {
        // The floor comes with the body responses: from the body port's subscription.
        const auto body = std::find_if(inputs.begin(), inputs.end(), [&](const auto& in) {
          return in.stage == c && in.declared->topic == st::topic::body_response;
        });
        const auto* bodies =
            body == inputs.end() ? nullptr : dynamic_cast<body_reader*>(body->reader.get());
        if (!bodies)
          throw std::logic_error("evaluator: a relayed floor needs the body responses over DDS");
        reader = relayed_floor_reader(bodies->subscription(), port, kinds[c]);
        writers_of = st::topic::body_response;
      } else {
        reader = subscribe(p, rt.run(), d, port, items, kinds[c]);
      }
      inputs.push_back({c, i, &port, writers_of, std::move(reader),
                        std::vector<double>(port.size(), 0.0),
                        std::vector<double>(port.size(), 0.0)});
    }
  std::vector<flow_writer> writers;
  for (std::size_t f = 0; f < flows.size(); ++f) {
    // A topic no other process of the run reads (the stages it feeds are beside it): a pooled
    // process does not publish it, since a reader some earlier run of the pool left matched
    // (dds::participant::keep_endpoints) would take its samples for nothing and hold the writer
    // back; a process of one run sends it after the report, off the grant-to-completion path.
    const bool unread = expected_readers(flows[f].topic, d, process) == 0;
    if (unread && rt.pooled()) continue;
    // The occupant's body responses carry the floor it was driven by when a sink rates it from
    // them (common::floor_relayed): its floor input's values at the step's end.
    floor_source relay;
    const auto c = flow_stage[f];
    if (flows[f].topic == st::topic::body_response && common::floor_relayed(d))
      for (std::size_t i = 0; i < chain.at(c).inputs().size(); ++i)
        if (chain.at(c).inputs()[i].topic == st::topic::floor_motion) {
          if (chain.at(c).inputs()[i].signals != st::floor_motion_signals())
            throw std::logic_error(kinds[c] + ": relays a floor without every floor signal");
          relay = [&chain, c, i] { return chain.input(c, i).end; };
        }
    writers.push_back({flows[f], publish(p, rt.run(), d, chain.at(c), flows[f], relay)});
    writers.back().writer->reserve(flows[f].batch);
    if (unread) writers.back().flow.before_report = false;
  }
  std::optional<dds::writer<dds::metric>> metrics;
  if (publishes_metrics)
    metrics.emplace(p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control));
  rt.add_drain([&] {
    for (auto& in : inputs) in.reader->drain();
  });

  rt.start(
      [&] {
        for (const auto& w : writers)
          if (w.writer->matched() < expected_readers(w.flow.topic, d, process)) return false;
        for (const auto& in : inputs)
          if (in.reader->matched() < expected_writers(in.writers_of, d, process)) return false;
        return !metrics || metrics->matched() >= 1;
      },
      [&] {
        return std::all_of(inputs.begin(), inputs.end(),
                           [](const auto& in) { return in.reader->has(runtime::probe_step); });
      },
      [&] {
        for (auto& w : writers) w.writer->probe();
        if (metrics) {
          dds::metric probe;
          probe.run = rt.run();
          probe.name = probe_metric_name;
          metrics->write(probe);
        }
      },
      runtime::grant_policy(d.grant_window, steps));
  if (lead > 0) rt.set_lead(lead);

  // Which steps of an input a step needs: k for what is sampled at the step's end, k − 1 for a
  // feedback held over the step (none at step 0, where the stages' feedback is not yet made),
  // both for a first-order hold.
  const auto has_inputs = [&](common::step_index k) {
    for (const auto& in : inputs) {
      const auto& r = *in.reader;
      switch (in.declared->input_hold) {
        case st::hold::sample:
          if (!r.has(k)) return false;
          break;
        case st::hold::zero_order:
          if (k > 0 && !r.has(k - 1)) return false;
          break;
        case st::hold::first_order:
          if (!r.has(k) || (k > 0 && !r.has(k - 1))) return false;
          break;
      }
    }
    return true;
  };
  const auto gather = [&](common::step_index k) {
    for (auto& in : inputs) {
      const auto hold = in.declared->input_hold;
      if (hold == st::hold::zero_order) {
        if (k > 0) in.reader->values(k - 1, in.begin);
        chain.set_input(in.stage, in.port, {in.begin, {}});
        continue;
      }
      in.reader->values(k, in.end);
      if (hold == st::hold::first_order && k > 0)
        in.reader->values(k - 1, in.begin);
      else
        std::copy(in.end.begin(), in.end.end(), in.begin.begin());
      chain.set_input(in.stage, in.port, {in.begin, in.end});
    }
  };
  const auto emit = [&](common::step_index k, bool before_report) {
    for (auto& w : writers) {
      if (w.flow.before_report != before_report) continue;
      w.writer->add(k);
      if (w.writer->steps() >= w.flow.batch) w.writer->write();
    }
  };

  rt.run_steps(
      0, steps, [&](common::step_index k) { return rt.granted() >= k && has_inputs(k); },
      [&](common::step_index k) {
        gather(k);
        if (k == 0)
          chain.initialize(0);
        else
          chain.do_step(common::step_time(k - 1, step_ns),
                        common::step_time(k, step_ns) - common::step_time(k - 1, step_ns));
        emit(k, true);
        rt.completed(k);
        emit(k, false);
        for (auto& in : inputs)
          in.reader->release_before(in.declared->input_hold == st::hold::sample ? k + 1 : k);
      },
      [&] {
        for (auto& w : writers)
          if (w.flow.flush_before_wait) w.writer->write();
      },
      [&](common::step_index k) {
        std::string what;
        for (const auto& in : inputs) {
          if (!what.empty()) what += " and ";
          const auto at = in.declared->input_hold == st::hold::zero_order ? k - 1 : k;
          what += in.declared->topic + " " + std::to_string(at) +
                  (in.declared->per_seat ? " of every seat" : "");
        }
        return what.empty() ? "the grant of step " + std::to_string(k) : what;
      });
  for (auto& w : writers) w.writer->write();

  if (!metrics) {
    rt.finish();
    return;
  }
  std::vector<st::metric_row> rated;
  try {
    rated = chain.finish();
  } catch (const std::exception& e) {
    throw runtime::run_failure(process + ": " + e.what());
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
