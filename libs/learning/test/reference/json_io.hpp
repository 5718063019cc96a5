// Writing Eigen matrices as JSON for the Python reference implementations (tests, benchmarks).
#pragma once

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace hubot::learning::reference {

/// [[a, b], [c, d]] with every digit a double needs.
inline std::string json_matrix(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s << (i ? "," : "") << "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s << (j ? "," : "") << m(i, j);
    s << "]";
  }
  s << "]";
  return s.str();
}

/// [a, b, c]
inline std::string json_vector(const Eigen::VectorXd& v) {
  const std::string m = json_matrix(v.transpose());
  return m.substr(1, m.size() - 2);
}

}  // namespace hubot::learning::reference
