// The objective and constraint expressions of `busride optimize`: a small recursive-descent
// parser (numbers, + - * /, parentheses, mean|max|min(POINT.METRIC), modes.body_max_hz).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "busride/common/error.hpp"
#include "busride/optim/optimize.hpp"

namespace busride::orchestration {

using common::input_error;

struct expression::node {
  enum class kind { number, aggregate, modes, add, sub, mul, div, neg } k = kind::number;
  double value = 0;
  std::string aggregate, point, metric;
  std::unique_ptr<node> a, b;
};

namespace {

using node = expression::node;

struct parser {
  const std::string& s;
  const std::string& where;
  std::size_t i = 0;

  [[noreturn]] void fail(const std::string& why) const {
    throw input_error(where, fmt::format("expression '{}': {} at character {}", s, why, i + 1));
  }
  void skip() {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  }
  bool eat(char c) {
    skip();
    if (i < s.size() && s[i] == c) {
      ++i;
      return true;
    }
    return false;
  }
  std::string ident() {
    skip();
    const std::size_t start = i;
    while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
    return s.substr(start, i - start);
  }
  std::unique_ptr<node> binary(node::kind k, std::unique_ptr<node> a, std::unique_ptr<node> b) {
    auto n = std::make_unique<node>();
    n->k = k;
    n->a = std::move(a);
    n->b = std::move(b);
    return n;
  }
  std::unique_ptr<node> expr() {
    auto left = term();
    for (;;) {
      if (eat('+'))
        left = binary(node::kind::add, std::move(left), term());
      else if (eat('-'))
        left = binary(node::kind::sub, std::move(left), term());
      else
        return left;
    }
  }
  std::unique_ptr<node> term() {
    auto left = unary();
    for (;;) {
      if (eat('*'))
        left = binary(node::kind::mul, std::move(left), unary());
      else if (eat('/'))
        left = binary(node::kind::div, std::move(left), unary());
      else
        return left;
    }
  }
  std::unique_ptr<node> unary() {
    if (eat('-')) {
      auto n = std::make_unique<node>();
      n->k = node::kind::neg;
      n->a = unary();
      return n;
    }
    return primary();
  }
  std::unique_ptr<node> primary() {
    skip();
    if (eat('(')) {
      auto n = expr();
      if (!eat(')')) fail("expected ')'");
      return n;
    }
    if (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) {
      std::size_t used = 0;
      auto n = std::make_unique<node>();
      try {
        n->value = std::stod(s.substr(i), &used);
      } catch (const std::exception&) {
        fail("expected a number");
      }
      i += used;
      return n;
    }
    const auto name = ident();
    if (name.empty()) fail(i < s.size() ? fmt::format("unexpected '{}'", s[i]) : "unexpected end");
    auto n = std::make_unique<node>();
    if (name == "modes") {
      if (!eat('.') || ident() != "body_max_hz") fail("the modes figure is modes.body_max_hz");
      n->k = node::kind::modes;
      return n;
    }
    if (name != "mean" && name != "max" && name != "min")
      fail("unknown '" + name + "' (expected mean(, max(, min(, modes.body_max_hz or a number)");
    n->k = node::kind::aggregate;
    n->aggregate = name;
    if (!eat('(')) fail("expected '(' after " + name);
    n->point = ident();
    if (n->point.empty() || !eat('.')) fail("expected POINT.METRIC, e.g. head.a_w");
    n->metric = ident();
    if (n->metric.empty()) fail("expected a metric after '" + n->point + ".'");
    if (!eat(')')) fail("expected ')'");
    return n;
  }
};

bool has_modes(const node& n) {
  if (n.k == node::kind::modes) return true;
  return (n.a && has_modes(*n.a)) || (n.b && has_modes(*n.b));
}

std::string known_metrics(const config::Results& r) {
  std::set<std::string> names;
  for (const auto& s : r.results())
    for (const auto& m : s.metrics()) names.insert(m.point() + "." + m.metric());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

double eval(const node& n, const expression::context& c, const std::string& text,
            const std::string& where) {
  switch (n.k) {
    case node::kind::number:
      return n.value;
    case node::kind::modes:
      return c.body_max_hz();
    case node::kind::neg:
      return -eval(*n.a, c, text, where);
    case node::kind::add:
      return eval(*n.a, c, text, where) + eval(*n.b, c, text, where);
    case node::kind::sub:
      return eval(*n.a, c, text, where) - eval(*n.b, c, text, where);
    case node::kind::mul:
      return eval(*n.a, c, text, where) * eval(*n.b, c, text, where);
    case node::kind::div:
      return eval(*n.a, c, text, where) / eval(*n.b, c, text, where);
    case node::kind::aggregate: {
      std::vector<double> v;
      for (const auto& s : c.results->results())
        for (const auto& m : s.metrics())
          if (m.point() == n.point && m.metric() == n.metric) v.push_back(m.value());
      if (v.empty())
        throw input_error(where, "expression '" + text + "': no run produced metric '" + n.point +
                                     "." + n.metric +
                                     "' (known metrics: " + known_metrics(*c.results) + ")");
      if (n.aggregate == "max") return *std::max_element(v.begin(), v.end());
      if (n.aggregate == "min") return *std::min_element(v.begin(), v.end());
      double sum = 0;
      for (const double x : v) sum += x;
      return sum / static_cast<double>(v.size());
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

expression::expression(const std::string& text, const std::string& where)
    : text_(text), where_(where) {
  parser p{text_, where_};
  root_ = p.expr();
  p.skip();
  if (p.i != text_.size()) p.fail(fmt::format("unexpected '{}'", text_[p.i]));
}
expression::~expression() = default;
expression::expression(expression&&) noexcept = default;
expression& expression::operator=(expression&&) noexcept = default;

double expression::evaluate(const context& c) const {
  return eval(*root_, c, text_, where_);
}

bool expression::uses_modes() const {
  return has_modes(*root_);
}

double constraint::value(const expression::context& c) const {
  const double v = lhs.evaluate(c);
  return upper ? v - bound : bound - v;
}

constraint parse_constraint(const std::string& text, const std::string& where) {
  auto at = text.rfind("<=");
  bool upper = true;
  if (at == std::string::npos) {
    at = text.rfind(">=");
    upper = false;
  }
  if (at == std::string::npos)
    throw input_error(where, "constraint '" + text + "': expected EXPR<=V or EXPR>=V");
  const std::string rhs = text.substr(at + 2);
  std::size_t used = 0;
  double bound = 0;
  try {
    bound = std::stod(rhs, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < rhs.size() && std::isspace(static_cast<unsigned char>(rhs[used]))) ++used;
  if (used == 0 || used != rhs.size() || !std::isfinite(bound))
    throw input_error(where, "constraint '" + text + "': the bound '" + rhs + "' is not a number");
  return constraint{text, expression(text.substr(0, at), where), bound, upper};
}

}  // namespace busride::orchestration
