#include "busride/common/vendor_code.hpp"

namespace busride::common {
namespace {
// initial-exec: a plain TLS slot, read from inside malloc (no lazy TLS allocation).
__attribute__((tls_model("initial-exec"))) thread_local bool vendor = false;
}  // namespace

bool in_vendor_code() {
  return vendor;
}

vendor_code::vendor_code() : was_(vendor) {
  vendor = true;
}
vendor_code::~vendor_code() {
  vendor = was_;
}

own_code::own_code() : was_(vendor) {
  vendor = false;
}
own_code::~own_code() {
  vendor = was_;
}

}  // namespace busride::common
