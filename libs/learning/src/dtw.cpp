// DTW over a window given as one column range per row; exact, banded and multiscale DTW
// differ only in the window.
#include "hubot/learning/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hubot::learning {
namespace {

using Index = Eigen::Index;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Window {
  std::vector<Index> lo, hi;  // inclusive column range per row
};

DtwResult solve(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Window& w) {
  const Index n = a.rows(), m = b.rows();
  std::vector<std::size_t> offset(static_cast<std::size_t>(n) + 1, 0);
  for (Index i = 0; i < n; ++i)
    offset[static_cast<std::size_t>(i) + 1] =
        offset[static_cast<std::size_t>(i)] +
        static_cast<std::size_t>(w.hi[static_cast<std::size_t>(i)] -
                                 w.lo[static_cast<std::size_t>(i)] + 1);
  std::vector<double> acc(offset.back(), kInf);
  auto at = [&](Index i, Index j) -> double {
    if (i < 0 || j < 0) return kInf;
    const auto r = static_cast<std::size_t>(i);
    if (j < w.lo[r] || j > w.hi[r]) return kInf;
    return acc[offset[r] + static_cast<std::size_t>(j - w.lo[r])];
  };
  // Samples as contiguous columns, so the local cost reads memory in order.
  const Eigen::MatrixXd as = a.transpose(), bs = b.transpose();
  for (Index i = 0; i < n; ++i) {
    const auto r = static_cast<std::size_t>(i);
    const Index lo = w.lo[r], hi = w.hi[r];
    double* row = acc.data() + offset[r];
    // The previous row's cells, reachable from this one as up (j) and diagonal (j − 1).
    const double* prev = i > 0 ? acc.data() + offset[r - 1] : nullptr;
    const Index plo = i > 0 ? w.lo[r - 1] : 0, phi = i > 0 ? w.hi[r - 1] : -1;
    const auto ai = as.col(i);
    for (Index j = lo; j <= hi; ++j) {
      const double c = (ai - bs.col(j)).norm();
      double best;
      if (i == 0 && j == 0) {
        best = 0.0;
      } else {
        const double left = j > lo ? row[j - 1 - lo] : kInf;
        const double up = (j >= plo && j <= phi) ? prev[j - plo] : kInf;
        const double diag = (j - 1 >= plo && j - 1 <= phi) ? prev[j - 1 - plo] : kInf;
        best = std::min({left, up, diag});
      }
      row[j - lo] = c + best;
    }
  }
  DtwResult out;
  out.cost = at(n - 1, m - 1);
  if (!std::isfinite(out.cost)) throw std::logic_error("DTW window does not connect the corners");
  Index i = n - 1, j = m - 1;
  out.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const double diag = at(i - 1, j - 1), up = at(i - 1, j), left = at(i, j - 1);
    if (diag <= up && diag <= left) {
      --i;
      --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
    out.path.emplace_back(i, j);
  }
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

void check(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() == 0 || b.rows() == 0) throw std::invalid_argument("DTW of an empty sequence");
  if (a.cols() != b.cols())
    throw std::invalid_argument("DTW of sequences with " + std::to_string(a.cols()) + " and " +
                                std::to_string(b.cols()) + " dimensions");
}

Eigen::MatrixXd halve(const Eigen::MatrixXd& x) {
  const Index n = (x.rows() + 1) / 2;
  Eigen::MatrixXd out(n, x.cols());
  for (Index i = 0; i < n; ++i) {
    if (2 * i + 1 < x.rows())
      out.row(i) = 0.5 * (x.row(2 * i) + x.row(2 * i + 1));
    else
      out.row(i) = x.row(2 * i);
  }
  return out;
}

}  // namespace

DtwResult dtw(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Index band) {
  check(a, b);
  const Index n = a.rows(), m = b.rows();
  Window w;
  w.lo.resize(static_cast<std::size_t>(n));
  w.hi.resize(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const auto r = static_cast<std::size_t>(i);
    if (band < 0) {
      w.lo[r] = 0;
      w.hi[r] = m - 1;
      continue;
    }
    const double centre =
        n == 1 ? 0.0
               : static_cast<double>(i) * static_cast<double>(m - 1) / static_cast<double>(n - 1);
    // The band is at least as wide as one diagonal step, so the corners stay connected.
    const double half = std::max<double>(static_cast<double>(band),
                                         static_cast<double>(m) / static_cast<double>(n));
    w.lo[r] = std::max<Index>(0, static_cast<Index>(std::floor(centre - half)));
    w.hi[r] = std::min<Index>(m - 1, static_cast<Index>(std::ceil(centre + half)));
  }
  return solve(a, b, w);
}

DtwResult dtw_multiscale(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Index radius) {
  check(a, b);
  const Index n = a.rows(), m = b.rows();
  if (n <= radius + 2 || m <= radius + 2) return dtw(a, b);
  const DtwResult coarse = dtw_multiscale(halve(a), halve(b), radius);
  Window w;
  w.lo.assign(static_cast<std::size_t>(n), m);
  w.hi.assign(static_cast<std::size_t>(n), -1);
  for (const auto& [ci, cj] : coarse.path) {
    for (Index i = 2 * ci - radius; i <= 2 * ci + 1 + radius; ++i) {
      if (i < 0 || i >= n) continue;
      const auto r = static_cast<std::size_t>(i);
      w.lo[r] = std::min(w.lo[r], std::max<Index>(0, 2 * cj - radius));
      w.hi[r] = std::max(w.hi[r], std::min<Index>(m - 1, 2 * cj + 1 + radius));
    }
  }
  return solve(a, b, w);
}

Eigen::MatrixXd warp_to(const DtwResult& r, const Eigen::MatrixXd& b, Index rows_of_a) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows_of_a, b.cols());
  Eigen::VectorXd count = Eigen::VectorXd::Zero(rows_of_a);
  for (const auto& [i, j] : r.path) {
    out.row(i) += b.row(j);
    count(i) += 1;
  }
  for (Index i = 0; i < rows_of_a; ++i) out.row(i) /= count(i);
  return out;
}

}  // namespace hubot::learning
