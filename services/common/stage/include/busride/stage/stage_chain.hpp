#pragma once
// Stages stepped in one process, in a fixed order, each input port wired to the one output port
// of its topic. A producer earlier in the order has stepped when its consumer steps: the consumer
// gets the values at t and t + h. A producer later in the order (a feedback, e.g. the occupant's
// seat force to the vehicle) has not: its consumer gets the value at t, held over the step, and
// must declare hold::zero_order. The same order and arithmetic as the component processes, so a
// chain in one process and a distributed run agree (docs/time-and-lockstep.md).
#include <functional>
#include <memory>
#include <vector>

#include "busride/stage/stage.hpp"

namespace busride::stage {

class stage_chain {
 public:
  // Throws std::invalid_argument naming the stage and port for an input without exactly one
  // producer, a producer that lacks a seat or signal the input asks for, or a feedback input
  // that is not zero-order hold.
  explicit stage_chain(std::vector<std::unique_ptr<stage>> stages);
  // Items of inputs for which external(stage, port, item) holds are not wired: the caller hands
  // their values to set_input before each initialize / do_step (a host whose other stages run
  // elsewhere; an item is a seat of a per-seat port, else 0). An input with every item external
  // needs no producer in the chain.
  using external_fn = std::function<bool(std::size_t stage, std::size_t port, std::size_t item)>;
  stage_chain(std::vector<std::unique_ptr<stage>> stages, const external_fn& external);
  // An input's values for its external items, in the input's layout (its other values are not
  // read), for the next initialize / do_step; the spans must stay valid until then.
  void set_input(std::size_t stage, std::size_t port, input_values values);
  // Whether some item of the input is external (set_input gives it).
  bool external(std::size_t stage, std::size_t port) const {
    const auto& w = wires_.at(stage).at(port);
    return w.external || w.mixed;
  }
  // The values the last initialize / do_step handed to an input.
  const input_values& input(std::size_t stage, std::size_t port) const {
    return in_.at(stage).at(port);
  }
  void initialize(common::time_ns t0);
  void do_step(common::time_ns t, common::time_ns h);
  // Each stage's finish(), in order.
  std::vector<metric_row> finish();
  stage& at(std::size_t i) { return *stages_.at(i); }
  std::size_t size() const { return stages_.size(); }

 private:
  // Where an input's values come from.
  struct wire {
    std::size_t producer, port;      // stage and output port
    bool feedback = false;           // the producer steps after the consumer
    bool external = false;           // not wired: set_input gives its values
    bool mixed = false;              // some items wired, the others (pick: outside) from set_input
    input_values given;              // set_input's values (external or mixed)
    std::vector<std::size_t> pick;   // index of each input value in the producer's output;
                                     // empty: the layouts are the same
    std::vector<double> begin, end;  // gathered values (pick non-empty)
  };
  static constexpr std::size_t outside = static_cast<std::size_t>(-1);  // a pick set_input gives
  // The producer's values an input reads at t (at_end false) or at t + h, in the producer's layout.
  std::span<const double> source(const wire& w, bool at_end) const;
  // The input's values at t or at t + h, in its own layout (gathered when the layouts differ).
  std::span<const double> view(wire& w, bool at_end);
  std::vector<std::unique_ptr<stage>> stages_;
  std::vector<std::vector<wire>> wires_;  // per stage, per input port
  // The value at t of every output port something reads with first-order hold, per stage and
  // port (empty: nobody does).
  std::vector<std::vector<std::vector<double>>> previous_;
  std::vector<std::vector<input_values>> in_;  // per stage: the values handed to it
};

}  // namespace busride::stage
