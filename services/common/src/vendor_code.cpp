#include "busride/common/vendor_code.hpp"

namespace busride::common {
namespace {
// initial-exec: a plain TLS slot, read from inside malloc (no lazy TLS allocation).
__attribute__((tls_model("initial-exec"))) thread_local bool vendor = false;
}  // namespace

bool in_vendor_code() {
  return vendor;
}

code_scope::code_scope(bool in_vendor) : was_(vendor) {
  vendor = in_vendor;
}
code_scope::~code_scope() {
  vendor = was_;
}

}  // namespace busride::common
