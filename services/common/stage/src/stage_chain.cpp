#include "busride/stage/stage_chain.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace busride::stage {
namespace {

std::string where(const stage& s, const port& p) {
  return "the " + std::string(s.kind()) + " stage's input '" + p.topic + "'";
}

std::size_t index_of(const std::vector<std::string>& names, const std::string& name,
                     const std::string& what, const std::string& context) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw std::invalid_argument(context + ": its producer has no " + what + " '" + name + "'");
  return static_cast<std::size_t>(it - names.begin());
}

}  // namespace

stage_chain::stage_chain(std::vector<std::unique_ptr<stage>> stages)
    : stage_chain(std::move(stages), [](std::size_t, std::size_t, std::size_t) { return false; }) {}

stage_chain::stage_chain(std::vector<std::unique_ptr<stage>> stages, const external_fn& external)
    : stages_(std::move(stages)),
      wires_(stages_.size()),
      previous_(stages_.size()),
      in_(stages_.size()) {
  for (std::size_t p = 0; p < stages_.size(); ++p)
    previous_[p].resize(stages_[p]->outputs().size());
  for (std::size_t c = 0; c < stages_.size(); ++c) {
    const auto& consumer = *stages_[c];
    for (const auto& in : consumer.inputs()) {
      const auto context = where(consumer, in);
      wire w{};
      const auto port = wires_[c].size();
      std::vector<bool> outside_item(in.items());
      std::size_t outside_items = 0;
      for (std::size_t item = 0; item < in.items(); ++item)
        outside_items += (outside_item[item] = external(c, port, item)) ? 1 : 0;
      if (outside_items == in.items()) {
        w.external = true;
        wires_[c].push_back(std::move(w));
        continue;
      }
      w.mixed = outside_items > 0;
      int producers = 0;
      for (std::size_t p = 0; p < stages_.size(); ++p)
        for (std::size_t o = 0; o < stages_[p]->outputs().size(); ++o)
          if (p != c && stages_[p]->outputs()[o].topic == in.topic) {
            w.producer = p;
            w.port = o;
            ++producers;
          }
      if (producers != 1)
        throw std::invalid_argument(context + " has " + std::to_string(producers) +
                                    " producers in the chain (needs one)");
      w.feedback = w.producer > c;
      if (w.feedback && in.input_hold != hold::zero_order)
        throw std::invalid_argument(context +
                                    " comes from a later stage: only a zero-order hold "
                                    "of its value at t can be given");
      const auto& out = stages_[w.producer]->outputs()[w.port];
      if (out.per_seat != in.per_seat)
        throw std::invalid_argument(context + ": per seat on one side only");
      for (std::size_t item = 0; item < in.items(); ++item) {
        if (outside_item[item]) {
          w.pick.insert(w.pick.end(), in.signals.size(), outside);
          continue;
        }
        const auto at = in.per_seat ? index_of(out.seats, in.seats[item], "seat", context) : 0;
        for (const auto& signal : in.signals)
          w.pick.push_back(at * out.signals.size() +
                           index_of(out.signals, signal, "signal", context));
      }
      bool same = !w.mixed && w.pick.size() == out.size();
      for (std::size_t i = 0; same && i < w.pick.size(); ++i) same = w.pick[i] == i;
      if (same) w.pick.clear();
      w.begin.resize(w.pick.size());
      w.end.resize(w.pick.size());
      if (!w.feedback && in.input_hold != hold::sample)
        previous_[w.producer][w.port].resize(out.size());
      wires_[c].push_back(std::move(w));
    }
    in_[c].resize(consumer.inputs().size());
  }
}

std::span<const double> stage_chain::source(const wire& w, bool at_end) const {
  // A later producer has not stepped yet: its current output is its value at t.
  if (at_end || w.feedback) return stages_[w.producer]->output(w.port);
  return previous_[w.producer][w.port];
}

std::span<const double> stage_chain::view(wire& w, bool at_end) {
  const auto from = source(w, at_end);
  if (w.pick.empty()) return from;
  auto& into = at_end ? w.end : w.begin;
  const auto given = at_end ? w.given.end : w.given.begin;
  for (std::size_t i = 0; i < w.pick.size(); ++i)
    into[i] = w.pick[i] == outside ? given[i] : from[w.pick[i]];
  return into;
}

void stage_chain::set_input(std::size_t stage, std::size_t port, input_values values) {
  if (!external(stage, port))
    throw std::logic_error(where(*stages_.at(stage), stages_[stage]->inputs().at(port)) +
                           " is wired in the chain: it takes no values from outside");
  auto& w = wires_[stage][port];
  if (w.external)
    in_[stage][port] = values;
  else
    w.given = values;
}

void stage_chain::initialize(common::time_ns t0) {
  for (std::size_t c = 0; c < stages_.size(); ++c) {
    const auto& inputs = stages_[c]->inputs();
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& w = wires_[c][i];
      if (w.external) continue;
      // A feedback input has no value yet at t0: the stage starts from its own (none given).
      if (w.feedback) {
        in_[c][i] = {};
        continue;
      }
      const auto now = view(w, true);
      in_[c][i] = {now, now};
    }
    stages_[c]->initialize(t0, in_[c]);
  }
}

void stage_chain::do_step(common::time_ns t, common::time_ns h) {
  for (std::size_t p = 0; p < stages_.size(); ++p)
    for (std::size_t o = 0; o < previous_[p].size(); ++o)
      if (!previous_[p][o].empty()) {
        const auto now = stages_[p]->output(o);
        std::copy(now.begin(), now.end(), previous_[p][o].begin());
      }
  for (std::size_t c = 0; c < stages_.size(); ++c) {
    const auto& inputs = stages_[c]->inputs();
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& w = wires_[c][i];
      if (w.external) continue;
      auto& v = in_[c][i];
      const auto mode = inputs[i].input_hold;
      v = {};
      if (mode != hold::sample) v.begin = view(w, false);   // the value at t
      if (mode != hold::zero_order) v.end = view(w, true);  // the value at t + h
    }
    stages_[c]->do_step(t, h, in_[c]);
  }
}

std::vector<metric_row> stage_chain::finish() {
  std::vector<metric_row> rows;
  for (auto& s : stages_) {
    auto r = s->finish();
    rows.insert(rows.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
  }
  return rows;
}

}  // namespace busride::stage
