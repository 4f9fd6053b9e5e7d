#pragma once
// What an exported FMU knows of its model, resolved at export time: names, numbers and matrices
// in one small text file (resources/model.txt), so that the FMU's library needs no protobuf
// parser, no configs/ folder and no busride installation. Numbers are written as C99 hex floats
// (%a): read back bit for bit.
#include <Eigen/Dense>

#include <map>
#include <string>
#include <vector>

namespace busride::fmu {

struct model_data {
  std::map<std::string, std::vector<std::string>> strings;  // names contain no white space
  std::map<std::string, double> numbers;
  std::map<std::string, Eigen::MatrixXd> matrices;

  // Each throws std::runtime_error naming the key when it is absent.
  const std::vector<std::string>& names(const std::string& key) const;
  const std::string& name(const std::string& key) const;  // the first of names(key)
  double number(const std::string& key) const;
  const Eigen::MatrixXd& matrix(const std::string& key) const;
};

// The file's first line, then one line per entry: "s KEY NAME...", "n KEY VALUE",
// "m KEY ROWS COLS VALUES..." (row-major).
inline constexpr const char* model_data_header = "busride-fmu-model 1";
std::string write_model_data(const model_data& d);
// Throws std::runtime_error naming `where` and the line for anything else.
model_data read_model_data(const std::string& text, const std::string& where);
// The FMU's guid: "{busride-" + a 64-bit FNV-1a hash of the model file's text + "}", so that an
// FMU's library refuses a modelDescription.xml written for other model data.
std::string guid_of(const std::string& model_text);

}  // namespace busride::fmu
