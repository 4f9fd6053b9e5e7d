// The in-process runner of stages: which values an input gets over a step (first-order hold from
// an earlier stage, the value at t from a later one), the picking of seats and signals by name,
// and the wiring errors named by stage and port.
#include <gtest/gtest.h>

#include <stdexcept>

#include "busride/stage/stage_chain.hpp"

namespace st = busride::stage;
using busride::common::time_ns;

namespace {

// Writes per seat (a, b, c) the values (t, 10 t, 100 t + seat) with t in ms.
class ramp final : public st::stage {
 public:
  explicit ramp(std::vector<std::string> seats) : seats_(seats.size()) {
    outputs_.push_back({"ramp", true, std::move(seats), {"t", "ten_t", "hundred_t"}});
    values_.resize(3 * seats_);
  }
  std::string_view kind() const override { return "ramp"; }
  void initialize(time_ns t0, std::span<const st::input_values>) override { set(t0); }
  void do_step(time_ns t, time_ns h, std::span<const st::input_values>) override { set(t + h); }
  std::span<const double> output(std::size_t) const override { return values_; }

 private:
  void set(time_ns t) {
    const double ms = static_cast<double>(t) / 1e6;
    for (std::size_t i = 0; i < seats_; ++i) {
      values_[3 * i] = ms;
      values_[3 * i + 1] = 10 * ms;
      values_[3 * i + 2] = 100 * ms + static_cast<double>(i);
    }
  }
  std::size_t seats_;
  std::vector<double> values_;
};

// Records what it was handed; its output "echo" is the sum of its first input's end values.
class probe final : public st::stage {
 public:
  probe(std::vector<st::port> inputs, bool echo) {
    inputs_ = std::move(inputs);
    if (echo) outputs_.push_back({"echo", false, {}, {"sum"}});
  }
  std::string_view kind() const override { return "probe"; }
  void initialize(time_ns, std::span<const st::input_values> in) override { take(in); }
  void do_step(time_ns, time_ns, std::span<const st::input_values> in) override { take(in); }
  std::span<const double> output(std::size_t) const override { return {&sum_, 1}; }
  std::vector<st::metric_row> finish() override {
    return {{"", "", "calls", static_cast<double>(calls_), "1"}};
  }
  std::vector<std::vector<double>> begin, end;  // the last values handed, per input

 private:
  void take(std::span<const st::input_values> in) {
    ++calls_;
    begin.clear();
    end.clear();
    for (const auto& v : in) {
      begin.emplace_back(v.begin.begin(), v.begin.end());
      end.emplace_back(v.end.begin(), v.end.end());
    }
    sum_ = 0;
    if (!in.empty())
      for (double x : in[0].end) sum_ += x;
  }
  int calls_ = 0;
  double sum_ = 0;
};

std::vector<std::unique_ptr<st::stage>> stages_of(std::unique_ptr<st::stage> a,
                                                  std::unique_ptr<st::stage> b) {
  std::vector<std::unique_ptr<st::stage>> v;
  v.push_back(std::move(a));
  v.push_back(std::move(b));
  return v;
}

std::string wiring_error(std::vector<std::unique_ptr<st::stage>> stages) {
  try {
    st::stage_chain chain(std::move(stages));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(stage_chain, first_order_hold_gives_both_ends_of_the_step_picked_by_seat_and_signal) {
  auto consumer = std::make_unique<probe>(
      std::vector<st::port>{{"ramp", true, {"c", "a"}, {"hundred_t", "t"}, st::hold::first_order}},
      false);
  auto* seen = consumer.get();
  st::stage_chain chain(stages_of(std::make_unique<ramp>(std::vector<std::string>{"a", "b", "c"}),
                                  std::move(consumer)));
  chain.initialize(0);
  EXPECT_EQ(seen->begin[0], (std::vector<double>{2.0, 0.0, 0.0, 0.0}));
  EXPECT_EQ(seen->end[0], seen->begin[0]);
  chain.do_step(3'000'000, 1'000'000);  // [3 ms, 4 ms]
  // Seat c (index 2) then a, each hundred_t then t.
  EXPECT_EQ(seen->begin[0], (std::vector<double>{0.0 + 2, 0.0, 0.0, 0.0}))
      << "the value at t is the producer's output before this step (it was at t0 = 0)";
  chain.do_step(4'000'000, 1'000'000);  // [4 ms, 5 ms]
  EXPECT_EQ(seen->begin[0], (std::vector<double>{402.0, 4.0, 400.0, 4.0}));
  EXPECT_EQ(seen->end[0], (std::vector<double>{502.0, 5.0, 500.0, 5.0}));
}

TEST(stage_chain, a_later_stage_feeds_back_its_value_at_t_held_over_the_step) {
  // The probe reads "echo" of a later probe, which sums the ramp's values at t + h.
  auto first = std::make_unique<probe>(
      std::vector<st::port>{{"echo", false, {}, {"sum"}, st::hold::zero_order}}, false);
  auto* seen = first.get();
  auto second = std::make_unique<probe>(
      std::vector<st::port>{{"ramp", false, {}, {"t"}, st::hold::sample}}, true);
  std::vector<std::unique_ptr<st::stage>> stages;
  stages.push_back(std::move(first));
  stages.push_back(std::make_unique<ramp>(std::vector<std::string>{}));
  stages.push_back(std::move(second));
  // The ramp has no seats: a per-seat port of none. A run-wide input cannot read it.
  EXPECT_NE(wiring_error(std::move(stages)).find("per seat on one side only"), std::string::npos);

  class clock final : public st::stage {
   public:
    clock() { outputs_.push_back({"ramp", false, {}, {"t"}}); }
    std::string_view kind() const override { return "clock"; }
    void initialize(time_ns t0, std::span<const st::input_values>) override { t_ = t0 / 1e6; }
    void do_step(time_ns t, time_ns h, std::span<const st::input_values>) override {
      t_ = static_cast<double>(t + h) / 1e6;
    }
    std::span<const double> output(std::size_t) const override { return {&t_, 1}; }
    double t_ = 0;
  };
  std::vector<std::unique_ptr<st::stage>> ok;
  auto reader = std::make_unique<probe>(
      std::vector<st::port>{{"echo", false, {}, {"sum"}, st::hold::zero_order}}, false);
  seen = reader.get();
  ok.push_back(std::move(reader));
  ok.push_back(std::make_unique<clock>());
  ok.push_back(std::make_unique<probe>(
      std::vector<st::port>{{"ramp", false, {}, {"t"}, st::hold::sample}}, true));
  st::stage_chain chain(std::move(ok));
  chain.initialize(0);
  EXPECT_TRUE(seen->begin[0].empty()) << "no value of a later stage exists at t0";
  chain.do_step(0, 1'000'000);
  EXPECT_EQ(seen->begin[0], std::vector<double>{0.0});  // the echo of t = 0, not of 1 ms
  EXPECT_TRUE(seen->end[0].empty());
  chain.do_step(1'000'000, 1'000'000);
  EXPECT_EQ(seen->begin[0], std::vector<double>{1.0});
  const auto rows = chain.finish();
  ASSERT_EQ(rows.size(), 2u);  // each probe's figure, in stage order
  EXPECT_EQ(rows[0].value, 3.0);
  EXPECT_EQ(rows[1].value, 3.0);
}

TEST(stage_chain, wiring_errors_name_the_stage_the_topic_and_what_is_missing) {
  auto lone = [](st::port p) {
    return stages_of(std::make_unique<ramp>(std::vector<std::string>{"a"}),
                     std::make_unique<probe>(std::vector<st::port>{std::move(p)}, false));
  };
  EXPECT_EQ(wiring_error(lone({"wind", false, {}, {"v"}})),
            "the probe stage's input 'wind' has 0 producers in the chain (needs one)");
  EXPECT_EQ(wiring_error(lone({"ramp", true, {"z"}, {"t"}})),
            "the probe stage's input 'ramp': its producer has no seat 'z'");
  EXPECT_EQ(wiring_error(lone({"ramp", true, {"a"}, {"speed"}})),
            "the probe stage's input 'ramp': its producer has no signal 'speed'");
  // A later producer can only give its value at t.
  std::vector<std::unique_ptr<st::stage>> feedback;
  feedback.push_back(std::make_unique<probe>(
      std::vector<st::port>{{"ramp", true, {"a"}, {"t"}, st::hold::first_order}}, false));
  feedback.push_back(std::make_unique<ramp>(std::vector<std::string>{"a"}));
  EXPECT_NE(wiring_error(std::move(feedback)).find("comes from a later stage"), std::string::npos);
}
