#include "busride/common/text_config.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <cctype>
#include <fstream>
#include <sstream>

#include "busride/common/error.hpp"

namespace busride::common {
namespace {

// Collects the first parser error with its position (protobuf reports 0-based line/column).
class first_error_collector : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (!has_error) {
      has_error = true;
      this->line = line + 1;
      this->column = column + 1;
      this->message = message;
    }
  }
  void AddWarning(int, int, const std::string&) override {}
  bool has_error = false;
  int line = 0;
  int column = 0;
  std::string message;
};

}  // namespace

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path.string(), "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void parse_text_config(const std::string& text, const std::string& source_name,
                       google::protobuf::Message& message) {
  google::protobuf::TextFormat::Parser parser;
  first_error_collector errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &message)) {
    throw input_error(location(source_name, errors.line, errors.column),
                      errors.has_error ? errors.message : "cannot parse text-format file");
  }
}

void load_config(const std::filesystem::path& path, google::protobuf::Message& message) {
  const std::string text = read_text_file(path);
  if (path.extension() == ".json") {
    google::protobuf::util::JsonParseOptions options;
    options.ignore_unknown_fields = false;
    const auto status = google::protobuf::util::JsonStringToMessage(text, &message, options);
    if (!status.ok()) throw input_error(path.string(), std::string(status.message()));
    return;
  }
  parse_text_config(text, path.string(), message);
}

std::pair<int, int> find_field_location(const std::string& text, const std::string& field_name,
                                        int occurrence) {
  int line = 1;
  std::size_t line_start = 0;
  int seen = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
      continue;
    }
    if (text.compare(i, field_name.size(), field_name) != 0) continue;
    const bool starts_word = i == 0 || !(std::isalnum(static_cast<unsigned char>(text[i - 1])) ||
                                         text[i - 1] == '_');
    std::size_t j = i + field_name.size();
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
    const bool ends_field = j < text.size() && (text[j] == ':' || text[j] == '{');
    if (starts_word && ends_field) {
      if (seen == occurrence) return {line, static_cast<int>(i - line_start) + 1};
      ++seen;
    }
  }
  return {0, 0};
}

}  // namespace busride::common
