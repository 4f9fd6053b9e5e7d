#pragma once
// Argument checks shared by the steppers (bad sizes or non-finite inputs must never turn into a
// silent NaN state).
#include <Eigen/Dense>

#include <stdexcept>
#include <string>

#include "busride/common/time.hpp"
#include "busride/linear/linear_system.hpp"

namespace busride::linear::detail {

inline void check_state_space(const state_space& ss, common::time_ns step, const char* who) {
  if (ss.a.rows() == 0 || ss.a.rows() != ss.a.cols() || ss.b.rows() != ss.a.rows())
    throw std::invalid_argument(std::string(who) + ": A must be square and B have A's rows");
  if (!ss.a.allFinite() || !ss.b.allFinite())
    throw std::invalid_argument(std::string(who) + ": non-finite entry in A or B");
  if (step <= 0)
    throw std::invalid_argument(std::string(who) + ": step must be positive, got " +
                                std::to_string(step) + " ns");
}

inline void check_vector(const Eigen::VectorXd& v, Eigen::Index size, const char* who,
                         const char* what) {
  if (v.size() != size)
    throw std::invalid_argument(std::string(who) + ": " + what + " has size " +
                                std::to_string(v.size()) + ", expected " + std::to_string(size));
  if (!v.allFinite()) throw std::invalid_argument(std::string(who) + ": non-finite " + what);
}

}  // namespace busride::linear::detail
