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

// While it lives, the calling thread runs the vendor's code (`vendor` true) or busride's.
class code_scope {
 public:
  explicit code_scope(bool vendor);
  ~code_scope();
  code_scope(const code_scope&) = delete;
  code_scope& operator=(const code_scope&) = delete;

 private:
  bool was_;
};

struct vendor_code : code_scope {
  vendor_code() : code_scope(true) {}
};
struct own_code : code_scope {
  own_code() : code_scope(false) {}
};

}  // namespace busride::common
