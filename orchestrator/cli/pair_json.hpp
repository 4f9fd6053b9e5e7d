#pragma once
// One pair of `busride compare --json` (also the pairs of `busride calibrate --json`).
#include <string>
#include <vector>

#include "busride/evaluator/comparison.hpp"
#include "cli/json_output.hpp"

namespace busride::cli {

inline json pair_json(const std::string& reference, const std::string& model,
                      const evaluator::pair_comparison& c, const std::vector<std::string>& notes) {
  const auto& e = c.errors;
  return {
      {"reference", reference},
      {"model", model},
      {"offset_s", num(c.offset_s)},
      {"rate_hz", num(c.rate_hz)},
      {"samples", c.samples},
      {"mae", num(e.mae)},
      {"mse", num(e.mse)},
      {"rmse", num(e.rmse)},
      {"mape", num(e.mape_percent)},
      {"mape_definition", "denominator the reference, samples with |reference| > 5 % of its peak"},
      {"mape_floor", num(e.mape_floor)},
      {"mape_study", num(c.mape_study_percent)},
      {"mape_study_definition", "the source study's eq. 4.9: denominator the model, every sample"},
      {"r", num(e.correlation)},
      {"r2", num(c.r2)},
      {"weighting", evaluator::to_string(c.w)},
      {"reference_a_w", num(c.reference_a_w)},
      {"model_a_w", num(c.model_a_w)},
      {"reference_vdv", num(c.reference_vdv)},
      {"model_vdv", num(c.model_vdv)},
      {"notes", notes}};
}

}  // namespace busride::cli
