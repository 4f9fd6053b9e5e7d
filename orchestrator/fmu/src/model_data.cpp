#include "busride/fmu/model_data.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace busride::fmu {
namespace {

template <class Map>
const auto& find(const Map& m, const std::string& key, const char* what) {
  const auto it = m.find(key);
  if (it == m.end())
    throw std::runtime_error("the FMU's model data has no " + std::string(what) + " '" + key + "'");
  return it->second;
}

void put_number(std::string& out, double v) {
  char text[64];
  std::snprintf(text, sizeof text, " %a", v);
  out += text;
}

}  // namespace

const std::vector<std::string>& model_data::names(const std::string& key) const {
  return find(strings, key, "names");
}
const std::string& model_data::name(const std::string& key) const {
  const auto& n = names(key);
  if (n.empty()) throw std::runtime_error("the FMU's model data has an empty '" + key + "'");
  return n.front();
}
double model_data::number(const std::string& key) const {
  return find(numbers, key, "number");
}
const Eigen::MatrixXd& model_data::matrix(const std::string& key) const {
  return find(matrices, key, "matrix");
}

std::string write_model_data(const model_data& d) {
  std::string out = std::string(model_data_header) + "\n";
  for (const auto& [key, names] : d.strings) {
    out += "s " + key;
    for (const auto& n : names) {
      if (n.empty() || n.find_first_of(" \t\n") != std::string::npos)
        throw std::invalid_argument("model data '" + key + "': name '" + n +
                                    "' is empty or contains white space");
      out += " " + n;
    }
    out += "\n";
  }
  for (const auto& [key, v] : d.numbers) {
    out += "n " + key;
    put_number(out, v);
    out += "\n";
  }
  for (const auto& [key, m] : d.matrices) {
    out += "m " + key + " " + std::to_string(m.rows()) + " " + std::to_string(m.cols());
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) put_number(out, m(i, j));
    out += "\n";
  }
  return out;
}

std::string guid_of(const std::string& model_text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : model_text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[40];
  std::snprintf(text, sizeof text, "{busride-%016llx}", static_cast<unsigned long long>(h));
  return text;
}

model_data read_model_data(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& why) -> std::runtime_error {
    return std::runtime_error(where + ":" + std::to_string(number) + ": " + why);
  };
  if (!std::getline(in, line) || line != model_data_header)
    throw std::runtime_error(where + ": not a busride FMU model file (first line must be '" +
                             model_data_header + "')");
  ++number;
  model_data d;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string type, key;
    fields >> type >> key;
    if (key.empty()) throw fail("an entry without a key");
    auto read_value = [&]() {
      std::string word;
      if (!(fields >> word)) throw fail("'" + key + "' has too few values");
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end || errno == ERANGE)
        throw fail("'" + word + "' is not a number");
      return v;
    };
    if (type == "s") {
      auto& names = d.strings[key];
      for (std::string w; fields >> w;) names.push_back(w);
    } else if (type == "n") {
      d.numbers[key] = read_value();
    } else if (type == "m") {
      long rows = -1, cols = -1;
      fields >> rows >> cols;
      if (!fields || rows < 0 || cols < 0) throw fail("matrix '" + key + "' has no valid size");
      Eigen::MatrixXd m(rows, cols);
      for (long i = 0; i < rows; ++i)
        for (long j = 0; j < cols; ++j) m(i, j) = read_value();
      d.matrices[key] = std::move(m);
    } else {
      throw fail("unknown entry type '" + type + "' (s, n or m)");
    }
    std::string extra;
    if (type != "s" && fields >> extra) throw fail("'" + key + "' has more values than its size");
  }
  return d;
}

}  // namespace busride::fmu
