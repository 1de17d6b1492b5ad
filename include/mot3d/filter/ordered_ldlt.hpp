#pragma once
/// \file
/// Eigen 3.4's LDLT of a small symmetric matrix and its solve, in Eigen's own operations and order, without
/// the dynamic-size blocked kernels Eigen runs them through (for a 7 x 7 innovation covariance those
/// kernels cost more than the arithmetic).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Core>

namespace mot3d::detail {

/// Eigen::LDLT<Eigen::Matrix<double, M, M>, Eigen::Lower> (Eigen 3.4, SSE2 build) rounded the same way:
/// compute() is ldlt_inplace<Lower>::unblocked (largest remaining diagonal first, its first on ties; the
/// row update an inner product from its first term, or with more than one row below a matrix-vector
/// product from +0 per row) and solve_transposed() is LDLT::solve of a row-major right-hand side (the
/// filter's `solve(pht.transpose()).transpose()`): the pivots, the unit-lower solve, D, the unit-upper solve and the
/// pivots back, the triangular solves as Eigen's triangular_solve_matrix solves a row-major system (from
/// the right, on the transpose) with panels of 4 (max(mr, nr) of its SSE2 kernel): each panel first takes
/// the rows already solved as one sum from +0, then its own rows term by term. The filter's property
/// test holds this to Eigen's own LDLT bit for bit, so another Eigen or an AVX build fails that test
/// rather than changing the tracks.
template <int M>
class OrderedLdlt {
 public:
  using Square = Eigen::Matrix<double, M, M>;

  /// Factorises s. Returns what `info() == Success && isPositive()` of Eigen's LDLT returns.
  bool compute(const Square& s) noexcept {
    m_ = s;
    enum class Sign { kZero, kPositive, kNegative, kIndefinite };
    Sign sign = Sign::kZero;
    bool ok = true;
    bool found_zero_pivot = false;
    std::array<double, M> temp{};
    for (int k = 0; k < M; ++k) {
      int p = k;
      double largest = std::abs(m_(k, k));
      for (int i = k + 1; i < M; ++i) {
        if (std::abs(m_(i, i)) > largest) {
          largest = std::abs(m_(i, i));
          p = i;
        }
      }
      pivots_[k] = p;
      if (p != k) {  // the swap of rows and columns k and p, on the lower triangle
        for (int c = 0; c < k; ++c) std::swap(m_(k, c), m_(p, c));
        for (int r = p + 1; r < M; ++r) std::swap(m_(r, k), m_(r, p));
        std::swap(m_(k, k), m_(p, p));
        for (int i = k + 1; i < p; ++i) {
          const double t = m_(i, k);
          m_(i, k) = m_(p, i);
          m_(p, i) = t;
        }
      }
      const int below = M - k - 1;
      if (k > 0) {
        for (int c = 0; c < k; ++c) temp[c] = m_(c, c) * m_(k, c);
        m_(k, k) -= dot_from_first(k, k, temp);
        if (below == 1) {
          m_(k + 1, k) += -1.0 * dot_from_first(k + 1, k, temp);  // a one-row product is an inner product
        } else if (below > 1) {
          for (int r = k + 1; r < M; ++r) {
            double acc = 0.0;
            for (int c = 0; c < k; ++c) acc += m_(r, c) * temp[c];
            m_(r, k) = acc * -1.0 + m_(r, k);
          }
        }
      }
      const double akk = m_(k, k);
      const bool pivot_valid = std::abs(akk) > 0.0;
      if (k == 0 && !pivot_valid) {  // a zero diagonal: fine only for the zero matrix
        for (int j = 0; j < M; ++j) {
          pivots_[j] = j;
          for (int r = j + 1; r < M; ++r) ok = ok && m_(r, j) == 0.0;
        }
        return ok;  // with a zero sign, which counts as positive
      }
      if (below > 0 && pivot_valid) {
        for (int r = k + 1; r < M; ++r) m_(r, k) /= akk;
      } else if (below > 0) {
        for (int r = k + 1; r < M; ++r) ok = ok && m_(r, k) == 0.0;
      }
      if (found_zero_pivot && pivot_valid) {
        ok = false;
      } else if (!pivot_valid) {
        found_zero_pivot = true;
      }
      if (sign == Sign::kPositive) {
        if (akk < 0.0) sign = Sign::kIndefinite;
      } else if (sign == Sign::kNegative) {
        if (akk > 0.0) sign = Sign::kIndefinite;
      } else if (sign == Sign::kZero) {
        if (akk > 0.0) {
          sign = Sign::kPositive;
        } else if (akk < 0.0) {
          sign = Sign::kNegative;
        }
      }
    }
    return ok && (sign == Sign::kPositive || sign == Sign::kZero);
  }

  /// bt <- (S^-1 bt^T)^T: the solution of S X = B given and returned transposed (X^T, C x M), as Eigen's
  /// `solve(bt.transpose()).transpose()` computes it. Each column of bt is one row of the system, so
  /// every step is a whole-column operation.
  template <int C>
  void solve_transposed(Eigen::Matrix<double, C, M>& bt) const noexcept {
    for (int k = 0; k < M; ++k) {
      if (pivots_[k] != k) bt.col(k).swap(bt.col(pivots_[k]));
    }
    // L Y = B, forward: each panel takes every row before it as one sum, then its own rows in order.
    for (int k1 = 0; k1 < M; k1 += kPanel) {
      const int end = std::min(M, k1 + kPanel);
      if (k1 > 0) {
        for (int r = k1; r < end; ++r) {
          Eigen::Matrix<double, C, 1> acc = Eigen::Matrix<double, C, 1>::Zero();
          for (int c = 0; c < k1; ++c) acc += bt.col(c) * m_(r, c);
          bt.col(r) += -1.0 * acc;
        }
      }
      for (int r = k1 + 1; r < end; ++r) {
        for (int c = k1; c < r; ++c) bt.col(r) -= bt.col(c) * m_(r, c);
      }
    }
    for (int i = 0; i < M; ++i) {
      if (std::abs(m_(i, i)) > std::numeric_limits<double>::min()) {
        bt.col(i) /= m_(i, i);
      } else {
        bt.col(i).setZero();
      }
    }
    // L^T X = Y, backward: the last panel holds M % 4 rows (or 4); each panel takes every row after it as
    // one sum, then its own rows, last first.
    for (int k1 = M - (M % kPanel != 0 ? M % kPanel : kPanel); k1 >= 0; k1 -= kPanel) {
      const int end = std::min(M, k1 + kPanel);
      if (end < M) {
        for (int r = k1; r < end; ++r) {
          Eigen::Matrix<double, C, 1> acc = Eigen::Matrix<double, C, 1>::Zero();
          for (int c = end; c < M; ++c) acc += bt.col(c) * m_(c, r);
          bt.col(r) += -1.0 * acc;
        }
      }
      for (int i = end - 2; i >= k1; --i) {
        for (int c = i + 1; c < end; ++c) bt.col(i) -= bt.col(c) * m_(c, i);
      }
    }
    for (int k = M - 1; k >= 0; --k) {
      if (pivots_[k] != k) bt.col(k).swap(bt.col(pivots_[k]));
    }
  }

 private:
  static constexpr int kPanel = 4;

  /// m_(r, 0..n-1) . temp, summed from its first term.
  [[nodiscard]] double dot_from_first(int r, int n, const std::array<double, M>& temp) const noexcept {
    double sum = m_(r, 0) * temp[0];
    for (int c = 1; c < n; ++c) sum = sum + m_(r, c) * temp[c];
    return sum;
  }

  Square m_ = Square::Zero();
  std::array<int, M> pivots_{};
};

}  // namespace mot3d::detail
