#pragma once
// Errors carry their context: what was wrong and where (file, line, column, field).
#include <stdexcept>
#include <string>

namespace busride::common {

// A configuration or input error: `where` names the file (and line/column/field when known).
class input_error : public std::runtime_error {
 public:
  input_error(std::string where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what), where_(std::move(where)) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

// Format "file:line:column" (line/column 1-based; 0 means unknown and is omitted).
std::string location(const std::string& file, int line = 0, int column = 0);

}  // namespace busride::common
