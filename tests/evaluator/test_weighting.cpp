// Frequency weightings against the analytic definition (ISO 2631-1 Annex A) and the standard's
// printed tables (tests/data/iso2631-1_table3_weightings.csv; sources in tests/data/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "busride/evaluator/weighting.hpp"

namespace ev = busride::evaluator;

namespace {

struct table_row {
  int band;
  double f_nominal, f_exact;
  std::string wk_x1000, wd_x1000;  // printed text, to know its precision
  std::string wk_exact, wd_exact;
};

std::vector<table_row> load_table() {
  const std::string path = std::string(BUSRIDE_TEST_DATA_DIR) + "/iso2631-1_table3_weightings.csv";
  std::ifstream in(path);
  // A missing table must fail the test, never let it pass on zero rows.
  if (!in) throw std::runtime_error("cannot read the reference table " + path);
  std::vector<table_row> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("band_n", 0) == 0) continue;
    std::stringstream ss(line);
    std::vector<std::string> f;
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    EXPECT_EQ(f.size(), 7u) << line;
    if (f.size() != 7) continue;
    rows.push_back({std::stoi(f[0]), std::stod(f[1]), std::stod(f[4]), f[2], f[3], f[5], f[6]});
  }
  EXPECT_EQ(rows.size(), 37u);
  return rows;
}

// Half a unit of the last printed digit: the precision the table is printed to.
double half_unit(const std::string& printed) {
  const auto dot = printed.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

// Half a unit of the 4th significant figure.
double sig4(double v) {
  return 0.5 * std::pow(10.0, std::floor(std::log10(v)) - 3) + 1e-12;
}

double third_octave(int n) {
  return std::pow(10.0, n / 10.0);
}

const ev::weighting all_weightings[] = {ev::weighting::band_limiting,
                                        ev::weighting::wk,
                                        ev::weighting::wd,
                                        ev::weighting::wc,
                                        ev::weighting::we,
                                        ev::weighting::wb};

// tests/data/bs6841_wb_parameters.csv: source → the 12 parameters.
std::map<std::string, std::vector<double>> load_wb() {
  const std::string path = std::string(BUSRIDE_TEST_DATA_DIR) + "/bs6841_wb_parameters.csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the reference table " + path);
  std::map<std::string, std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("source", 0) == 0) continue;
    std::stringstream ss(line);
    std::string source, cell;
    std::getline(ss, source, ',');
    while (std::getline(ss, cell, ',')) out[source].push_back(std::stod(cell));
    EXPECT_EQ(out[source].size(), 12u) << line;
  }
  EXPECT_EQ(out.size(), 2u);
  return out;
}

}  // namespace

TEST(Weighting, AnalyticMatchesIsoTable3WithinPrintedPrecision) {
  for (const auto& r : load_table()) {
    // ISO 2631-1 Table 3 prints factors x1000 at the nominal band frequencies; ISO 8041-1
    // Annex B prints 4-digit factors at the exact centres 10^(n/10). The extra 1e-9 only absorbs
    // binary rounding of the printed decimal.
    const double wk = std::abs(ev::analytic_response(ev::weighting::wk, r.f_exact));
    const double wd = std::abs(ev::analytic_response(ev::weighting::wd, r.f_exact));
    const double wk_nom = std::abs(ev::analytic_response(ev::weighting::wk, r.f_nominal));
    const double wd_nom = std::abs(ev::analytic_response(ev::weighting::wd, r.f_nominal));
    // One unit of the last printed digit: a few entries are one unit off a correct rounding of
    // the definition (Table 3: Wk 484 at 1.25 Hz and 768 at 16 Hz, definition 484.5 and 768.7;
    // Annex B: Wd 0.4081 at 5.012 Hz, definition 0.40815), as printed tables often are.
    EXPECT_NEAR(1000 * wk_nom, std::stod(r.wk_x1000), 2 * half_unit(r.wk_x1000) + 1e-9) << r.band;
    EXPECT_NEAR(wk, std::stod(r.wk_exact), 2 * half_unit(r.wk_exact) + 1e-12) << r.band;
    EXPECT_NEAR(wd, std::stod(r.wd_exact), 2 * half_unit(r.wd_exact) + 1e-12) << r.band;
    if (r.band == 10) {
      // The known misprint: Table 3 prints 212 for Wd at 10 Hz; the definition gives 201.7.
      EXPECT_NEAR(1000 * wd_nom, 201.7, 0.05);
      EXPECT_GT(std::stod(r.wd_x1000) - 1000 * wd_nom, 10.0);
    } else {
      EXPECT_NEAR(1000 * wd_nom, std::stod(r.wd_x1000), 2 * half_unit(r.wd_x1000) + 1e-9) << r.band;
    }
  }
}

TEST(Weighting, WcAndWeMatchIso8041AnnexB) {
  // ISO 8041-1:2017 Annex B Tables B.2 (Wc) and B.4 (We), 4 significant figures, at band centres
  // 10^(n/10) Hz, as transcribed in github.com/jmrplens/phonometry
  // tests/reference_data/vibration.py (we could not consult the standard itself).
  const std::pair<int, double> wc[] = {{-10, 0.06238}, {0, 0.991},   {5, 1.023},
                                       {10, 0.7762},   {15, 0.2549}, {20, 0.05665}};
  const std::pair<int, double> we[] = {{-10, 0.06252}, {0, 0.8798},   {5, 0.3218},
                                       {10, 0.1002},   {15, 0.03147}, {20, 0.007071}};
  for (auto [n, v] : wc)
    EXPECT_NEAR(std::abs(ev::analytic_response(ev::weighting::wc, third_octave(n))), v, sig4(v))
        << n;
  for (auto [n, v] : we)
    EXPECT_NEAR(std::abs(ev::analytic_response(ev::weighting::we, third_octave(n))), v, sig4(v))
        << n;
}

// Worst relative magnitude error of the digital filter over bands n_lo..n_hi (capped below
// 0.45 fs).
double worst_error(ev::weighting w, double fs, int n_lo, int n_hi) {
  const ev::weighting_filter filt(w, fs);
  double worst = 0;
  for (int n = n_lo; n <= n_hi; ++n) {
    const double f = third_octave(n);
    if (f > 0.45 * fs) break;
    const double err =
        std::abs(std::abs(filt.response(f)) / std::abs(ev::analytic_response(w, f)) - 1.0);
    worst = std::max(worst, err);
  }
  return worst;
}

TEST(Weighting, DigitalWithinQuarterPercentTo80HzFrom500Hz) {
  // Acceptance: 0.5 % at every one-third-octave centre up to 80 Hz for fs >= 1 kHz. The design
  // holds 0.25 % (measured <= 0.14 %) from 500 Hz on.
  for (double fs : {500.0, 1000.0, 1024.0, 2000.0, 2500.0, 4096.0, 5000.0, 10000.0})
    for (auto w : all_weightings) {
      const double e = worst_error(w, fs, -10, 19);
      EXPECT_LT(e, 0.0025) << ev::to_string(w) << " at fs " << fs;
      RecordProperty(std::string(ev::to_string(w)) + "_" + std::to_string(int(fs)), e);
    }
}

TEST(Weighting, DigitalAt250HzWithinStatedTwoPercent) {
  for (auto w : all_weightings) {
    const double e = worst_error(w, 250.0, -10, 19);
    EXPECT_LT(e, 0.02) << ev::to_string(w);
    // Up to 25 Hz it is better: within 0.6 % (measured 0.49 %).
    EXPECT_LT(worst_error(w, 250.0, -10, 14), 0.006) << ev::to_string(w);
  }
}

TEST(Weighting, DigitalAbove80HzWithinStatedBounds) {
  for (double fs : {1000.0, 2000.0, 5000.0})
    for (auto w : all_weightings) EXPECT_LT(worst_error(w, fs, 20, 26), 0.06) << fs;
  for (auto w : all_weightings) EXPECT_LT(worst_error(w, 10000.0, 20, 26), 0.005);
}

TEST(Weighting, DigitalMatchesPrintedTableAtHighRates) {
  // At 10 kHz the filter error (< 0.01 % to 80 Hz) is below the table's print rounding, so the
  // digital filter reproduces the printed 4-digit factors outright; at 1 kHz within the print
  // rounding plus the stated 0.25 %.
  for (const auto& r : load_table()) {
    if (r.f_exact > 80) continue;
    for (double fs : {1000.0, 10000.0}) {
      const double slack = fs >= 10000 ? 1e-4 : 2.5e-3;
      const double wk = std::abs(ev::weighting_filter(ev::weighting::wk, fs).response(r.f_exact));
      const double wd = std::abs(ev::weighting_filter(ev::weighting::wd, fs).response(r.f_exact));
      const double tk = std::stod(r.wk_exact), td = std::stod(r.wd_exact);
      EXPECT_NEAR(wk, tk, half_unit(r.wk_exact) + slack * tk) << r.band << " fs " << fs;
      EXPECT_NEAR(wd, td, half_unit(r.wd_exact) + slack * td) << r.band << " fs " << fs;
    }
  }
}

TEST(Weighting, PhaseFollowsAnalogUpToOneSampleShift) {
  // The minimum-phase digital sections run about one sample ahead of the analog filter (the
  // analog low-pass impulse response starts at zero; its sampled version would carry a z^-1).
  // A pure time shift changes no metric; what is left after delaying one sample must be small.
  for (double fs : {1000.0, 5000.0}) {
    const ev::weighting_filter filt(ev::weighting::wk, fs);
    double worst = 0;
    for (int n = -5; n <= 19; ++n) {
      const double f = third_octave(n);
      const std::complex<double> delay = std::polar(1.0, -2.0 * M_PI * f / fs);  // one sample
      worst = std::max(worst, std::abs(std::arg(filt.response(f) * delay /
                                                ev::analytic_response(ev::weighting::wk, f))));
    }
    EXPECT_LT(worst * 180 / M_PI, 3.0) << fs;
  }
}

TEST(Weighting, SectionsAreStable) {
  for (double fs : {250.0, 1000.0, 10000.0})
    for (auto w : all_weightings) {
      const ev::weighting_filter filt(w, fs);
      for (const auto& b : filt.sections()) {
        EXPECT_LT(b.a2, 1.0);
        EXPECT_LT(std::abs(b.a1), 1.0 + b.a2);
      }
    }
}

TEST(Weighting, SteadySineGetsAnalyticGain) {
  // Time domain: a 4 Hz sine through the Wk filter at 1 kHz settles to amplitude |H(4 Hz)|.
  const double fs = 1000, f = 4;
  ev::weighting_filter filt(ev::weighting::wk, fs);
  double peak = 0;
  for (int i = 0; i < 40000; ++i) {
    const double y = filt.process(std::sin(2 * M_PI * f * i / fs));
    if (i > 30000) peak = std::max(peak, std::abs(y));
  }
  EXPECT_NEAR(peak, std::abs(ev::analytic_response(ev::weighting::wk, f)), 2e-3);
}

TEST(Weighting, RejectsUnsupportedRates) {
  EXPECT_THROW(ev::weighting_filter(ev::weighting::wk, 200.0), std::invalid_argument);
  EXPECT_THROW(ev::weighting_filter(ev::weighting::wd, 20000.0), std::invalid_argument);
  EXPECT_THROW(ev::weighting_filter(ev::weighting::wk, std::nan("")), std::invalid_argument);
}

// BS 6841 Wb: the transfer function BS 6841's own parameters define (its form: the upward step
// 1 at 0 Hz, times K) is ours, whose parameters are ISO 8041's (the form of ISO 2631-1, K 1.024).
TEST(Weighting, Bs6841WbFollowsTheStandardsParameters) {
  const auto wb = load_wb();
  const auto& bs = wb.at("bs6841");
  const auto& iso = wb.at("iso8041");
  const auto p = ev::parameters(ev::weighting::wb);
  // Our parameters are the table's; the two sources' gains are one, in their two forms.
  EXPECT_EQ(p.f1, iso[0]);
  EXPECT_EQ(p.f2, iso[2]);
  EXPECT_EQ(p.f3, iso[4]);
  EXPECT_EQ(p.f4, iso[5]);
  EXPECT_EQ(p.q4, iso[6]);
  EXPECT_EQ(p.f5, iso[7]);
  EXPECT_EQ(p.q5, iso[8]);
  EXPECT_EQ(p.f6, iso[9]);
  EXPECT_EQ(p.q6, iso[10]);
  EXPECT_NEAR(p.k, iso[11], 1e-12);
  EXPECT_NEAR(bs[11] * (bs[9] / bs[7]) * (bs[9] / bs[7]), iso[11], 1e-12);
  for (int i : {0, 2, 4, 5, 6, 7, 8, 9, 10}) EXPECT_EQ(bs[i], iso[i]) << i;
  // BS 6841's form, written out here from its own row.
  auto bs_form = [&](double f, double q_band) {
    const std::complex<double> s(0, 2 * M_PI * f);
    const double w1 = 2 * M_PI * bs[0], w2 = 2 * M_PI * bs[2], w3 = 2 * M_PI * bs[4],
                 w4 = 2 * M_PI * bs[5], w5 = 2 * M_PI * bs[7], w6 = 2 * M_PI * bs[9];
    const auto hh = s * s / (s * s + w1 / q_band * s + w1 * w1);
    const auto hl = w2 * w2 / (s * s + w2 / q_band * s + w2 * w2);
    const auto ht = (1.0 + s / w3) / (1.0 + s / (bs[6] * w4) + s * s / (w4 * w4));
    const auto hs = (1.0 + s / (bs[8] * w5) + s * s / (w5 * w5)) /
                    (1.0 + s / (bs[10] * w6) + s * s / (w6 * w6));
    return bs[11] * hh * hl * ht * hs;
  };
  for (int n = -10; n <= 26; ++n) {
    const double f = third_octave(n);
    const double ours = std::abs(ev::analytic_response(ev::weighting::wb, f));
    // With ISO 8041's exact Q1 = Q2 = 1/√2 the two forms are one function; with BS 6841's
    // rounded 0.71, |H| moves by at most 0.4 % (at the band limits).
    const double exact = std::abs(bs_form(f, iso[1])), rounded = std::abs(bs_form(f, bs[1]));
    EXPECT_NEAR(ours, exact, 1e-6 * exact) << f << " Hz";
    EXPECT_NEAR(ours, rounded, 5e-3 * rounded) << f << " Hz";
  }
  // The shape that sets Wb apart from Wk: 0.4 below 1 Hz, about 1.02 near 8 Hz.
  EXPECT_NEAR(std::abs(ev::analytic_response(ev::weighting::wb, 1.0)), 0.4, 0.02);
  EXPECT_GT(std::abs(ev::analytic_response(ev::weighting::wb, 8.0)), 0.95);
}

TEST(Weighting, ParsesNames) {
  EXPECT_EQ(ev::parse_weighting("WB"), ev::weighting::wb);
  EXPECT_EQ(ev::parse_weighting("Wk"), ev::weighting::wk);
  EXPECT_EQ(ev::parse_weighting("wd"), ev::weighting::wd);
  EXPECT_EQ(ev::parse_weighting("band"), ev::weighting::band_limiting);
  EXPECT_FALSE(ev::parse_weighting("wz").has_value());
}

TEST(Weighting, SettledFilterPassesAConstantAsItsDcGain) {
  // Settled on x0, a constant input x0 gives the steady output H(0)·x0 from the first sample:
  // 0 for the weightings (the high-pass), x0 for no filter at all.
  ev::weighting_filter filt(ev::weighting::wk, 1000.0);
  filt.settle(9.81);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(filt.process(9.81), 0.0, 1e-9);
  ev::weighting_filter none(ev::weighting::none, 1000.0);
  none.settle(2.0);
  EXPECT_EQ(none.process(2.0), 2.0);
}
