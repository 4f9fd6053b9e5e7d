#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "busride/road/road.hpp"
#include "random_util.hpp"

namespace busride::road {

double iso8608_gd0(char road_class) {
  if (road_class < 'A' || road_class > 'H')
    throw std::invalid_argument(std::string("unknown ISO 8608 class '") + road_class +
                                "' (expected A..H)");
  return 16e-6 * std::pow(4.0, road_class - 'A');
}

double iso8608_psd(char road_class, double n_cpm) {
  const double ratio = n_cpm / iso8608_n0_cpm;
  return iso8608_gd0(road_class) / (ratio * ratio);
}

double iso8608_variance(char road_class, double n1_cpm, double n2_cpm) {
  return iso8608_gd0(road_class) * iso8608_n0_cpm * iso8608_n0_cpm * (1.0 / n1_cpm - 1.0 / n2_cpm);
}

std::vector<cosine_term> iso8608_terms(char road_class, double n1_cpm, double n2_cpm, int terms,
                                       std::uint64_t seed) {
  if (!(n1_cpm > 0.0) || !(n2_cpm > n1_cpm) || !std::isfinite(n2_cpm))
    throw std::invalid_argument("ISO 8608 band needs 0 < n1 < n2");
  if (terms < 1) throw std::invalid_argument("ISO 8608 synthesis needs at least one term");
  uniform_source uniform(seed);
  std::vector<cosine_term> out;
  out.reserve(static_cast<std::size_t>(terms));
  // Equal bins Δn: lines 1/Δn apart in distance-frequency, so a profile a few km long already
  // averages the cross terms and its sample variance is close to σ².
  const double width = (n2_cpm - n1_cpm) / terms;
  for (int i = 0; i < terms; ++i) {
    const double lo = n1_cpm + width * i;
    const double hi = i + 1 == terms ? n2_cpm : n1_cpm + width * (i + 1);
    // Geometric centre: Gd(n_i)·Δn equals the bin's exact integral of the n^-2 law.
    const double centre = std::sqrt(lo * hi);
    const double amplitude = std::sqrt(2.0 * iso8608_psd(road_class, centre) * (hi - lo));
    out.push_back({amplitude, centre, 2.0 * std::numbers::pi * uniform()});
  }
  return out;
}

}  // namespace busride::road
