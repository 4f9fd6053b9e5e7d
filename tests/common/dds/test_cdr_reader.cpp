// The transport's own reader of serialized samples (services/common/dds/src/cdr_reader.hpp):
// XCDR1 as OMG DDS-XTypes 1.3 §7.4.1 lays it out, built here byte by byte from those rules, in
// either byte order; a malformed sample is refused with a message naming its type.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdr_reader.hpp"

namespace {

using busride::dds::detail::cdr_reader;

// A serialized sample: the 4-byte encapsulation header, then the body as given.
struct bytes {
  std::vector<unsigned char> b;
  bool big;
  explicit bytes(bool big_endian)
      : b{0, static_cast<unsigned char>(big_endian ? 0 : 1), 0, 0}, big(big_endian) {}
  void pad(std::size_t to) {
    while ((b.size() - 4) % to != 0) b.push_back(0xee);  // alignment from the body's start
  }
  void u(std::uint64_t v, std::size_t n) {
    pad(n);
    for (std::size_t i = 0; i < n; ++i)
      b.push_back(static_cast<unsigned char>(v >> (8 * (big ? n - 1 - i : i))));
  }
  void str(const std::string& s) {
    u(s.size() + 1, 4);
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
};

void expect_a_sample(bool big) {
  // string, int64, bool, sequence<double>, sequence<string>, int32
  bytes in(big);
  in.str("run-1");
  in.u(static_cast<std::uint64_t>(-3), 8);
  in.u(1, 1);
  in.u(2, 4);
  double x = 0.25, y = -1e300;
  std::uint64_t bx, by;
  std::memcpy(&bx, &x, 8);
  std::memcpy(&by, &y, 8);
  in.u(bx, 8);
  in.u(by, 8);
  in.u(2, 4);
  in.str("front_passenger");
  in.str("row3");
  in.u(42, 4);
  cdr_reader r(in.b.data(), in.b.size(), "T");
  std::string run;
  std::int64_t k = 0;
  bool flag = false;
  std::vector<double> v;
  std::vector<std::string> seats;
  std::int32_t n = 0;
  r.read(run);
  r.read(k);
  r.read(flag);
  r.read(v);
  r.read(seats);
  r.read(n);
  EXPECT_EQ(run, "run-1");
  EXPECT_EQ(k, -3);
  EXPECT_TRUE(flag);
  EXPECT_EQ(v, (std::vector<double>{0.25, -1e300}));
  EXPECT_EQ(seats, (std::vector<std::string>{"front_passenger", "row3"}));
  EXPECT_EQ(n, 42);
}

TEST(CdrReader, ReadsEveryMemberKindInEitherByteOrder) {
  expect_a_sample(false);
  expect_a_sample(true);
}

// An empty sequence has no padding after its count (the next member follows at once).
TEST(CdrReader, AnEmptySequenceHasNoPadding) {
  bytes in(false);
  in.u(0, 4);  // sequence<double> of none, ends at body offset 4 (not 8-aligned)
  in.u(7, 4);  // int32 right after it
  cdr_reader r(in.b.data(), in.b.size(), "T");
  std::vector<double> v{1.0};
  std::int32_t n = 0;
  r.read(v);
  r.read(n);
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(n, 7);
}

// Read into the same string again: it keeps its storage (what makes a reused sample allocate
// nothing).
TEST(CdrReader, ReadsIntoWhatAStringAlreadyHolds) {
  bytes in(false);
  in.str("a-run-id-longer-than-fifteen");
  in.str("short");
  cdr_reader r(in.b.data(), in.b.size(), "T");
  std::string s;
  r.read(s);
  const auto* storage = s.data();
  r.read(s);
  EXPECT_EQ(s, "short");
  EXPECT_EQ(s.data(), storage);
}

TEST(CdrReader, AMalformedSampleIsRefusedNamingItsType) {
  const auto refused = [](const std::vector<unsigned char>& b, const char* why) {
    try {
      cdr_reader r(b.data(), b.size(), "busride::msg::StepGrant");
      std::string s;
      std::int64_t k;
      r.read(s);
      r.read(k);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("malformed busride::msg::StepGrant sample"),
                std::string::npos)
          << e.what();
    }
  };
  refused({0, 1}, "no header");
  refused({0, 7, 0, 0, 1, 0, 0, 0, 0}, "XCDR2 encapsulation");
  bytes ok(false);
  ok.str("run");
  ok.u(5, 8);
  auto cut = ok.b;
  cut.pop_back();
  refused(cut, "its last member cut short");
  bytes long_string(false);
  long_string.u(1000, 4);  // a string longer than the sample
  refused(long_string.b, "a string past the end");
  bytes many(false);
  many.u(0x7fffffff, 4);  // a sequence that counts more than the sample holds
  try {
    cdr_reader r(many.b.data(), many.b.size(), "busride::msg::StepGrant");
    std::vector<double> v;
    r.read(v);
    ADD_FAILURE() << "accepted a sequence of 2^31 doubles in 4 bytes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("counts more elements"), std::string::npos) << e.what();
  }
}

}  // namespace
