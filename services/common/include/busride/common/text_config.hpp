#pragma once
// Loading protobuf configuration files: text format (.textproto/.pbtxt/.txtpb) or JSON (.json).
// Every failure throws input_error naming file, line, column and the offending field.
#include <google/protobuf/message.h>

#include <filesystem>
#include <string>

namespace busride::common {

// Parse `path` into `message` (text format, or JSON when the file ends in .json).
void load_config(const std::filesystem::path& path, google::protobuf::Message& message);

// Parse text-format `text` (named `source_name` in messages) into `message`.
void parse_text_config(const std::string& text, const std::string& source_name,
                       google::protobuf::Message& message);

// Find the (line, column) of the first occurrence of `field_name:` or `field_name {` in a
// text-format file, so validation errors found after parsing can still point at a line.
// Returns {0, 0} when not found.
std::pair<int, int> find_field_location(const std::string& text, const std::string& field_name,
                                        int occurrence = 0);

std::string read_text_file(const std::filesystem::path& path);

}  // namespace busride::common
