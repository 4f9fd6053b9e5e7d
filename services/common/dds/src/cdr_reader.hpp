#pragma once
// Internal to busride_dds: reads a serialized sample (XCDR1 of an @final struct, as both vendors
// put it on the wire for idl/busride.idl) into existing C++ fields, in place. Strings and vectors
// are assigned over what they held, so a reader that takes into the same sample step after step
// allocates nothing once its fields have grown to their size (issue 25: no heap allocation on
// the step path). The vendors' own readers do not do this: Cyclone's loaned samples have their
// strings and sequences freed and allocated again on every take, and fastcdr 1.0 builds every
// string it reads as a temporary std::string.
//
// The encoding (OMG DDS-XTypes 1.3, 7.4.1 "Extended CDR encoding version 1"): a 4-byte
// encapsulation header (identifier CDR_BE 0x0000 or CDR_LE 0x0001, then 2 bytes of options),
// then the members in IDL order, each primitive aligned to its size (8 at most) from the end of
// the header; a string is its uint32 length including the terminating NUL, then its bytes; a
// sequence its uint32 count, then its elements (no padding when it has none).
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace busride::dds::detail {

class cdr_reader {
 public:
  // `data` holds the whole serialized sample, header included; `type` names it in errors.
  cdr_reader(const void* data, std::size_t size, const char* type)
      : p_(static_cast<const unsigned char*>(data)), size_(size), type_(type) {
    if (size_ < 4) fail("shorter than its encapsulation header");
    const unsigned id = (unsigned{p_[0]} << 8) | p_[1];
    if (id != 0x0000 && id != 0x0001) fail("encapsulation is not plain XCDR1 (CDR_BE or CDR_LE)");
    swap_ = (id == 0x0001) != (std::endian::native == std::endian::little);
    body_ = p_ + 4;
    size_ -= 4;
  }

  void read(bool& v) { v = *need(1) != 0; }
  void read(std::int32_t& v) { v = scalar<std::int32_t>(); }
  void read(std::int64_t& v) { v = scalar<std::int64_t>(); }
  void read(double& v) { v = scalar<double>(); }
  void read(std::string& s) {
    const auto n = scalar<std::uint32_t>();
    if (n == 0) {
      s.clear();
      return;
    }
    const auto* c = reinterpret_cast<const char*>(need(n));
    s.assign(c, c[n - 1] == '\0' ? n - 1 : n);  // in place: no allocation within capacity
  }
  void read(std::vector<double>& v) {
    const auto n = count(sizeof(double));
    v.resize(n);
    if (n == 0) return;
    align(sizeof(double));
    const auto* src = need(n * sizeof(double));
    std::memcpy(v.data(), src, n * sizeof(double));
    if (swap_)
      for (auto& x : v) x = std::bit_cast<double>(byteswap(std::bit_cast<std::uint64_t>(x)));
  }
  void read(std::vector<std::string>& v) {
    v.resize(count(4));  // keeps the strings it already holds, and their capacity
    for (auto& s : v) read(s);
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(std::string("malformed ") + type_ + " sample: " + what);
  }
  void align(std::size_t n) { at_ = (at_ + n - 1) & ~(n - 1); }
  const unsigned char* need(std::size_t n) {
    if (at_ > size_ || size_ - at_ < n) fail("a member runs past its end");
    const auto* q = body_ + at_;
    at_ += n;
    return q;
  }
  // A sequence's count, checked against what is left (each element takes at least `least` bytes).
  std::size_t count(std::size_t least) {
    const auto n = scalar<std::uint32_t>();
    if (n > (size_ - at_) / least) fail("a sequence counts more elements than it holds");
    return n;
  }
  static std::uint64_t byteswap(std::uint64_t x) { return __builtin_bswap64(x); }
  static std::uint32_t byteswap(std::uint32_t x) { return __builtin_bswap32(x); }
  template <class U>
  U scalar() {
    align(sizeof(U));
    U v;
    std::memcpy(&v, need(sizeof(U)), sizeof(U));
    if (swap_) {
      using raw = std::conditional_t<sizeof(U) == 8, std::uint64_t, std::uint32_t>;
      v = std::bit_cast<U>(byteswap(std::bit_cast<raw>(v)));
    }
    return v;
  }

  const unsigned char* p_;
  const unsigned char* body_ = nullptr;
  std::size_t size_;
  std::size_t at_ = 0;
  const char* type_;
  bool swap_ = false;
};

}  // namespace busride::dds::detail
