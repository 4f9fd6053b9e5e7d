#pragma once
// The JSON output of the commands that print JSON (evaluate, analyze, compare, repeats, modes,
// occupant-response), through nlohmann::ordered_json: keys stay in the order they are set, and a
// double prints as the shortest text that reads back to the same double. Also the cells of their
// text tables ("n/a" when not finite).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

namespace busride::cli {

using json = nlohmann::ordered_json;

// A figure: null when it is not finite (never NaN). An integral one prints as an integer (4, not
// 4.0), as these commands always printed it; it reads back to the same double either way.
inline json num(double v) {
  if (!std::isfinite(v)) return nullptr;
  constexpr double exact_integers = 9007199254740992.0;  // 2^53
  if (v == std::trunc(v) && std::abs(v) < exact_integers && !(v == 0 && std::signbit(v)))
    return static_cast<std::int64_t>(v);
  return v;
}

inline json numbers(std::span<const double> v) {
  json out = json::array();
  for (const double x : v) out.push_back(num(x));
  return out;
}

// One compact line, as printed on standard output. Bytes that are not UTF-8 (a file or column
// name) become U+FFFD rather than failing the command.
inline std::string json_line(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

// A figure of a text table: `spec` (e.g. "{:.4g}") applied, or "n/a" when it is undefined (not a
// finite number). The command also says why on standard error, so no NaN passes unannounced.
inline std::string cell(double v, std::string_view spec) {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : "n/a";
}

}  // namespace busride::cli
