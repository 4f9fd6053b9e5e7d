#pragma once
// Whether the calling thread runs a DDS vendor library's code (issue 25). The runtime's
// allocation counter (runtime/alloc_counter.hpp) counts the allocations made meanwhile apart from
// busride's own, so a step's allocations can be told apart: what busride does (0 after warm-up)
// and what a vendor's write or take does inside its library (docs/realtime-stalls.md).
//
//   { common::vendor_code in_vendor; dds_write(...); }  // the transport, around a vendor call
//   { common::own_code ours; ... }  // our code the vendor calls back (a type's deserializer)

namespace busride::common {

bool in_vendor_code();

class vendor_code {
 public:
  vendor_code();
  ~vendor_code();
  vendor_code(const vendor_code&) = delete;
  vendor_code& operator=(const vendor_code&) = delete;

 private:
  bool was_;
};

class own_code {
 public:
  own_code();
  ~own_code();
  own_code(const own_code&) = delete;
  own_code& operator=(const own_code&) = delete;

 private:
  bool was_;
};

}  // namespace busride::common
