#include "busride/common/error.hpp"

#include <sstream>

namespace busride::common {

std::string location(const std::string& file, int line, int column) {
  // Built with a stream: GCC 12 warns falsely (-Wrestrict) on chained string operator+.
  std::ostringstream out;
  out << file;
  if (line > 0) {
    out << ':' << line;
    if (column > 0) out << ':' << column;
  }
  return out.str();
}

}  // namespace busride::common
