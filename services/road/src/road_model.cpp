#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/road/road.hpp"
#include "random_util.hpp"
#include "road.pb.h"

namespace busride::road {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr std::uint64_t default_seed = 1;
constexpr double default_n1_cpm = 0.01;
constexpr double default_n2_cpm = 10.0;
constexpr int default_iso_terms = 1000;
constexpr int max_terms = 100000;
constexpr double default_table_step_m = 0.01;
constexpr std::size_t default_table_min_terms = 65;

// Reports the first invalid field: `path` as shown to the user, `leaf` as written in the file.
struct checker {
  const field_locator& locate;
  [[noreturn]] void fail(const std::string& path, const std::string& leaf, const std::string& what,
                         int occurrence = 0) const {
    throw common::input_error(locate(leaf, occurrence), "field '" + path + "': " + what);
  }
  void finite(double v, const std::string& path, const std::string& leaf, int occ = 0) const {
    if (!std::isfinite(v)) fail(path, leaf, "must be finite, got " + std::to_string(v), occ);
  }
  void non_negative(double v, const std::string& path, const std::string& leaf, int occ = 0) const {
    finite(v, path, leaf, occ);
    if (v < 0.0) fail(path, leaf, "must be >= 0, got " + std::to_string(v), occ);
  }
  void positive(double v, const std::string& path, const std::string& leaf, int occ = 0) const {
    finite(v, path, leaf, occ);
    if (!(v > 0.0)) fail(path, leaf, "must be > 0, got " + std::to_string(v), occ);
  }
};

bool is_sum_kind(const config::Road& c) {
  return c.has_iso8608() || c.has_random() || c.has_sine();
}

char iso_class(const config::Road& c) {
  return static_cast<char>(std::toupper(static_cast<unsigned char>(c.iso8608().road_class()[0])));
}

void validate_bump(const checker& check, const config::Bump& b, const std::string& kind) {
  check.non_negative(b.height_m(), kind + ".height_m", "height_m");
  check.positive(b.length_m(), kind + ".length_m", "length_m");
  switch (b.placement_case()) {
    case config::Bump::kPositionM:
      check.finite(b.position_m(), kind + ".position_m", "position_m");
      break;
    case config::Bump::kLeadInM:
      check.non_negative(b.lead_in_m(), kind + ".lead_in_m", "lead_in_m");
      break;
    default:
      check.fail(kind, kind, "needs a placement: position_m or lead_in_m");
  }
}

double shortest_wavelength(const config::Road& c) {
  if (c.has_sine()) return c.sine().wavelength_m();
  if (c.has_iso8608())
    return 1.0 /
           (c.iso8608().has_max_frequency_cpm() ? c.iso8608().max_frequency_cpm() : default_n2_cpm);
  const auto& r = c.random();
  if (r.components_size() == 0) return r.min_wavelength_m();
  double shortest = HUGE_VAL;
  for (const auto& k : r.components()) shortest = std::min(shortest, k.wavelength_m());
  return shortest;
}

std::vector<cosine_term> sine_terms(double amplitude, double wavelength, double phase) {
  // sin(x) = cos(x − π/2)
  return {{amplitude, 1.0 / wavelength, phase - 0.5 * std::numbers::pi}};
}

// Right-track terms: per term right = ρ·left + √(1−ρ²)·other (other: same a and n, new phase).
std::vector<cosine_term> mixed_terms(const std::vector<cosine_term>& left, double rho,
                                     std::uint64_t seed) {
  uniform_source uniform(derive_seed(seed, 1));
  const double other = std::sqrt(std::max(0.0, 1.0 - rho * rho));
  std::vector<cosine_term> right;
  right.reserve(left.size());
  for (const auto& t : left) {
    const double chi = two_pi * uniform();
    const std::complex<double> c =
        rho * std::polar(1.0, t.phase_rad) + other * std::polar(1.0, chi);
    right.push_back({t.amplitude_m * std::abs(c), t.frequency_cpm, std::arg(c)});
  }
  return right;
}

}  // namespace

void validate_road(const config::Road& c, const field_locator& locate) {
  const checker check{locate};
  switch (c.kind_case()) {
    case config::Road::kSine:
      check.non_negative(c.sine().amplitude_m(), "sine.amplitude_m", "amplitude_m");
      check.positive(c.sine().wavelength_m(), "sine.wavelength_m", "wavelength_m");
      check.finite(c.sine().phase_rad(), "sine.phase_rad", "phase_rad");
      break;
    case config::Road::kSineBump:
      validate_bump(check, c.sine_bump(), "sine_bump");
      break;
    case config::Road::kPulseBump:
      validate_bump(check, c.pulse_bump(), "pulse_bump");
      break;
    case config::Road::kRandom: {
      const auto& r = c.random();
      if (r.components_size() > 0) {
        if (r.count() != 0 || r.min_wavelength_m() != 0 || r.max_wavelength_m() != 0 ||
            r.rms_m() != 0)
          check.fail(
              "random", "random",
              "give either components or a random set (count, wavelengths, rms_m), not both");
        if (r.components_size() > max_terms)
          check.fail("random.components", "components", "more than 100000 components");
        for (int k = 0; k < r.components_size(); ++k) {
          const std::string p = "random.components[" + std::to_string(k) + "].";
          check.non_negative(r.components(k).amplitude_m(), p + "amplitude_m", "amplitude_m", k);
          check.positive(r.components(k).wavelength_m(), p + "wavelength_m", "wavelength_m", k);
          check.finite(r.components(k).phase_rad(), p + "phase_rad", "phase_rad", k);
        }
      } else {
        if (r.count() < 1 || r.count() > static_cast<unsigned>(max_terms))
          check.fail(
              "random.count", "count",
              "must be in [1, 100000] (or give components), got " + std::to_string(r.count()));
        check.positive(r.min_wavelength_m(), "random.min_wavelength_m", "min_wavelength_m");
        check.positive(r.max_wavelength_m(), "random.max_wavelength_m", "max_wavelength_m");
        if (!(r.max_wavelength_m() > r.min_wavelength_m()))
          check.fail("random.max_wavelength_m", "max_wavelength_m", "must exceed min_wavelength_m");
        check.non_negative(r.rms_m(), "random.rms_m", "rms_m");
      }
      break;
    }
    case config::Road::kIso8608: {
      const auto& iso = c.iso8608();
      const std::string& k = iso.road_class();
      if (k.size() != 1 || std::toupper(static_cast<unsigned char>(k[0])) < 'A' ||
          std::toupper(static_cast<unsigned char>(k[0])) > 'H')
        check.fail("iso8608.road_class", "road_class",
                   "unknown ISO 8608 class '" + k + "' (expected one of A..H)");
      const double n1 = iso.has_min_frequency_cpm() ? iso.min_frequency_cpm() : default_n1_cpm;
      const double n2 = iso.has_max_frequency_cpm() ? iso.max_frequency_cpm() : default_n2_cpm;
      check.positive(n1, "iso8608.min_frequency_cpm", "min_frequency_cpm");
      check.positive(n2, "iso8608.max_frequency_cpm", "max_frequency_cpm");
      if (!(n1 < n2))
        check.fail(
            iso.has_max_frequency_cpm() ? "iso8608.max_frequency_cpm" : "iso8608.min_frequency_cpm",
            iso.has_max_frequency_cpm() ? "max_frequency_cpm" : "min_frequency_cpm",
            "band needs min_frequency_cpm < max_frequency_cpm, got " + std::to_string(n1) +
                " >= " + std::to_string(n2));
      if (iso.has_terms() && (iso.terms() < 1 || iso.terms() > static_cast<unsigned>(max_terms)))
        check.fail("iso8608.terms", "terms",
                   "must be in [1, 100000], got " + std::to_string(iso.terms()));
      break;
    }
    default:
      check.fail("kind", "", "no road kind given (sine, sine_bump, pulse_bump, random, iso8608)");
  }

  switch (c.tracks()) {
    case config::TRACKS_DEFAULT:
    case config::COHERENT:
    case config::LEFT_ONLY:
    case config::RIGHT_ONLY:
      break;
    case config::INDEPENDENT:
    case config::CORRELATED:
      if (!c.has_random() && !c.has_iso8608())
        check.fail("tracks", "tracks",
                   std::string(config::TrackMode_Name(c.tracks())) +
                       " tracks need a random or iso8608 road");
      break;
    default:
      check.fail("tracks", "tracks", "unknown track mode " + std::to_string(c.tracks()));
  }
  check.finite(c.correlation(), "correlation", "correlation");
  if (c.tracks() == config::CORRELATED) {
    if (c.correlation() < 0.0 || c.correlation() > 1.0)
      check.fail("correlation", "correlation",
                 "must be in [0, 1], got " + std::to_string(c.correlation()));
  } else if (c.correlation() != 0.0) {
    check.fail("correlation", "correlation", "is used only with tracks: CORRELATED");
  }

  if (c.has_table_step_m()) {
    check.non_negative(c.table_step_m(), "table_step_m", "table_step_m");
    if (!is_sum_kind(c) && c.table_step_m() != 0.0)
      check.fail("table_step_m", "table_step_m", "applies only to sine, random and iso8608 roads");
    if (is_sum_kind(c) && c.table_step_m() > shortest_wavelength(c) / 8.0)
      check.fail("table_step_m", "table_step_m",
                 "must be <= shortest wavelength / 8 = " +
                     std::to_string(shortest_wavelength(c) / 8.0) + " m for accuracy");
  }
}

road_model::road_model(std::shared_ptr<const profile> left, std::shared_ptr<const profile> right,
                       std::string name)
    : tracks_{std::move(left), std::move(right)}, name_(std::move(name)) {
  if (!tracks_[0] || !tracks_[1]) throw std::invalid_argument("road_model needs two profiles");
}

road_model::~road_model() = default;
road_model::road_model(const road_model& o)
    : tracks_(o.tracks_),
      name_(o.name_),
      lead_in_m_(o.lead_in_m_),
      config_(o.config_ ? std::make_unique<config::Road>(*o.config_) : nullptr) {}
road_model& road_model::operator=(const road_model& o) {
  if (this != &o) *this = road_model(o);
  return *this;
}
road_model::road_model(road_model&&) noexcept = default;
road_model& road_model::operator=(road_model&&) noexcept = default;

const profile& road_model::track(int track) const {
  if (track != left_track && track != right_track)
    throw std::out_of_range("road track must be 0 (left) or 1 (right), got " +
                            std::to_string(track));
  return *tracks_[static_cast<std::size_t>(track)];
}

double road_model::elevation(int t, double s_m) const {
  return track(t).elevation(s_m);
}
double road_model::slope(int t, double s_m) const {
  return track(t).slope(s_m);
}
void road_model::evaluate(int t, double s_m, double& z_m, double& slope) const {
  track(t).evaluate(s_m, z_m, slope);
}

road_model road_model::anchored(double front_contact_s_m) const {
  if (!lead_in_m_ || !config_) return *this;
  config::Road placed = *config_;
  config::Bump* bump =
      placed.has_sine_bump() ? placed.mutable_sine_bump() : placed.mutable_pulse_bump();
  bump->set_position_m(front_contact_s_m + *lead_in_m_);
  return from_config(placed, name_);
}

road_model road_model::from_config(const config::Road& c, const std::string& where) {
  validate_road(c, [&](const std::string&, int) { return where; });
  const std::uint64_t seed = c.has_seed() ? c.seed() : default_seed;

  std::shared_ptr<const profile> single;  // deterministic kinds: one shape
  std::vector<cosine_term> left_terms;
  std::optional<double> lead_in;
  config::TrackMode mode = c.tracks();

  if (c.has_sine_bump() || c.has_pulse_bump()) {
    const auto& b = c.has_sine_bump() ? c.sine_bump() : c.pulse_bump();
    double start = 0.0;
    if (b.has_lead_in_m()) {
      lead_in = b.lead_in_m();
      start = b.lead_in_m();  // front contact at s = 0 until anchored()
    } else {
      start = b.position_m();
    }
    if (c.has_sine_bump())
      single = std::make_shared<cosine_bump_profile>(b.height_m(), b.length_m(), start);
    else
      single = std::make_shared<half_sine_bump_profile>(b.height_m(), b.length_m(), start);
    if (mode == config::TRACKS_DEFAULT) mode = config::COHERENT;
  } else if (c.has_sine()) {
    left_terms = sine_terms(c.sine().amplitude_m(), c.sine().wavelength_m(), c.sine().phase_rad());
    if (mode == config::TRACKS_DEFAULT) mode = config::COHERENT;
  } else if (c.has_random()) {
    const auto& r = c.random();
    if (r.components_size() > 0) {
      for (const auto& k : r.components()) {
        auto t = sine_terms(k.amplitude_m(), k.wavelength_m(), k.phase_rad());
        left_terms.push_back(t.front());
      }
      if (mode == config::TRACKS_DEFAULT) mode = config::COHERENT;
    } else {
      uniform_source uniform(seed);
      const double n_lo = 1.0 / r.max_wavelength_m(), n_hi = 1.0 / r.min_wavelength_m();
      const double a = r.rms_m() * std::sqrt(2.0 / r.count());
      for (unsigned i = 0; i < r.count(); ++i) {
        const double n = n_lo + (n_hi - n_lo) * uniform();
        left_terms.push_back({a, n, two_pi * uniform()});
      }
      if (mode == config::TRACKS_DEFAULT) mode = config::INDEPENDENT;
    }
  } else {
    const auto& iso = c.iso8608();
    left_terms = iso8608_terms(
        iso_class(c), iso.has_min_frequency_cpm() ? iso.min_frequency_cpm() : default_n1_cpm,
        iso.has_max_frequency_cpm() ? iso.max_frequency_cpm() : default_n2_cpm,
        iso.has_terms() ? static_cast<int>(iso.terms()) : default_iso_terms, seed);
    if (mode == config::TRACKS_DEFAULT) mode = config::INDEPENDENT;
  }

  std::shared_ptr<const profile> left, right;
  const auto flat = std::make_shared<flat_profile>();
  if (single) {
    left = right = single;
  } else {
    double step = 0.0;
    if (c.has_table_step_m())
      step = c.table_step_m();
    else if (left_terms.size() >= default_table_min_terms)
      step = std::min(default_table_step_m, shortest_wavelength(c) / 8.0);
    const auto wrap = [step](std::vector<cosine_term> terms) -> std::shared_ptr<const profile> {
      auto exact = std::make_shared<const cosine_sum_profile>(std::move(terms));
      if (step > 0.0) return std::make_shared<tabulated_profile>(exact, step);
      return exact;
    };
    left = wrap(left_terms);
    if (mode == config::INDEPENDENT)
      right = wrap(mixed_terms(left_terms, 0.0, seed));
    else if (mode == config::CORRELATED)
      right = wrap(mixed_terms(left_terms, c.correlation(), seed));
    else
      right = left;
  }
  if (mode == config::LEFT_ONLY) right = flat;
  if (mode == config::RIGHT_ONLY) left = flat;

  road_model model(left, right, c.name());
  if (lead_in) {
    model.lead_in_m_ = lead_in;
    model.config_ = std::make_unique<config::Road>(c);
  }
  return model;
}

road_model load_road(const std::filesystem::path& path) {
  config::Road c;
  common::load_config(path, c);
  const std::string file = path.string();
  const bool json = path.extension() == ".json";
  const std::string text = json ? std::string() : common::read_text_file(path);
  validate_road(c, [&](const std::string& field, int occurrence) {
    if (json || field.empty()) return file;
    const auto [line, column] = common::find_field_location(text, field, occurrence);
    return common::location(file, line, column);
  });
  return road_model::from_config(c, file);
}

}  // namespace busride::road
