#pragma once
/// \file
/// A linear Kalman filter on fixed-size Eigen matrices.

#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "mot3d/filter/ordered_ldlt.hpp"

namespace mot3d {

/// Linear Kalman filter with an N-dimensional state and M-dimensional measurements.
///
/// Predict:  x <- F x,                 P <- F P F^T + Q
/// Update:   y = z - H x,  S = H P H^T + R,  K = P H^T S^-1,
///           x <- x + K y, P <- (I - K H) P (I - K H)^T + K R K^T      (Joseph form, keeps P symmetric PSD)
/// S is factorised once per update with LDLT (for M = 7 Eigen's LDLT replayed operation for operation,
/// detail::OrderedLdlt); nothing allocates. Invariant: P is symmetric positive
/// semi-definite and x, P are finite as long as the inputs are (update() refuses a non-finite or singular
/// innovation and leaves the filter unchanged).
///
/// Structure is used where it is exact, so results equal the dense products' to the bit. A constant-
/// velocity F (the identity plus unit entries: position += velocity) turns F x, F P and F P F^T into a few
/// row and column additions: each entry is one sum a + b of exact products, whatever the order. An
/// observation H = [I 0] (the measurement is the leading M state entries) makes H x, H P H^T and P H^T
/// block selections and K H a zero-padded K. Any other F or H takes the dense products. The gain and the
/// Joseph-form products, whose summation order matters in general, use structure only for a covariance of
/// the constant-velocity pattern (structured_gain(): at most two non-zero terms an entry, whose sum has
/// one value in any order). The sign of a zero is kept dense-exact too: a dense
/// row sum that contains a +0 product turns -0 into +0, which adding +0.0 reproduces; every row of these
/// products has one as long as the state holds a positive entry off the row's own non-zeros (the box sizes).
template <int N, int M>
class KalmanFilter {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  using StateCov = Eigen::Matrix<double, N, N>;
  using Measurement = Eigen::Matrix<double, M, 1>;
  using MeasurementCov = Eigen::Matrix<double, M, M>;
  using Observation = Eigen::Matrix<double, M, N>;

  /// A transition F with its process noise Q, and F's structure, found once (see predict()).
  struct Transition {
    StateCov f, q;
    std::array<std::pair<int, int>, N> couplings{};
    int coupled = -1;  ///< the number of unit couplings, -1 for a general F
    Transition(const StateCov& f_in, const StateCov& q_in) : f(f_in), q(q_in) {
      coupled = unit_couplings(f, couplings);
    }
  };

  /// An observation model H with its noise R, and whether H = [I 0] and R is diagonal, found once.
  struct Sensor {
    Observation h;
    MeasurementCov r;
    bool leading = false;   ///< H = [I 0]: the measurement is the leading M entries of the state
    bool diagonal = false;  ///< R is finite and diagonal
    Sensor(const Observation& h_in, const MeasurementCov& r_in)
        : h(h_in), r(r_in), leading(observes_leading(h)), diagonal(r.allFinite() && r.isDiagonal(0.0)) {}
  };

  KalmanFilter() = default;
  KalmanFilter(const State& x0, const StateCov& p0) : x_(x0), p_(p0) {}

  /// Advances the state by the transition F with process noise Q.
  void predict(const StateCov& f, const StateCov& q) noexcept { predict(Transition(f, q)); }

  void predict(const Transition& t) noexcept {
    predict_state(t, x_);
    predict_covariance(t, p_);
  }

  /// The two halves of predict(), for a caller that keeps covariances apart from states (the tracker shares
  /// one P among the tracks whose covariances are equal bit for bit): x <- F x and P <- F P F^T + Q.
  static void predict_state(const Transition& t, State& x) noexcept {
    if (t.coupled < 0) {  // a general F
      x = t.f * x;
      return;
    }
    // F = I + unit couplings (entry i gains entry j, j never itself coupled): each entry of F x, F P and
    // (F P) F^T is one sum of two exact products, a + b, the dense products' value in any order.
    for (int c = 0; c < t.coupled; ++c) x(t.couplings[c].first) += x(t.couplings[c].second);
    x.array() += 0.0;  // -0 -> +0, as the dense sums' +0 products make it (x + 0.0 is no identity)
  }
  static void predict_covariance(const Transition& t, StateCov& p) noexcept {
    if (t.coupled < 0) {
      p = t.f * p * t.f.transpose() + t.q;
      return;
    }
    for (int c = 0; c < t.coupled; ++c) p.row(t.couplings[c].first) += p.row(t.couplings[c].second);
    for (int c = 0; c < t.coupled; ++c) p.col(t.couplings[c].first) += p.col(t.couplings[c].second);
    p += t.q;  // Q's +0 entries do the same for P
  }

  /// Innovation covariance S = H P H^T + R of the current state.
  [[nodiscard]] MeasurementCov innovation_covariance(const Observation& h, const MeasurementCov& r) const noexcept {
    return innovation_covariance(Sensor(h, r));
  }

  [[nodiscard]] MeasurementCov innovation_covariance(const Sensor& o) const noexcept {
    return innovation_covariance(p_, o);
  }
  /// S = H P H^T + R of covariance p.
  [[nodiscard]] static MeasurementCov innovation_covariance(const StateCov& p, const Sensor& o) noexcept {
    if (o.leading) return p.template topLeftCorner<M, M>() + o.r;
    return o.h * p * o.h.transpose() + o.r;
  }

  /// Fuses measurement z (model H, noise R). Returns false, leaving the filter unchanged, when the
  /// innovation covariance is not positive definite or the result would not be finite.
  bool update(const Measurement& z, const Observation& h, const MeasurementCov& r) noexcept {
    return update(z, Sensor(h, r));
  }

  bool update(const Measurement& z, const Sensor& o) noexcept {
    Gain g;
    return gain(p_, o, g) && apply(z, o, g);
  }

  /// The covariance half of an update: the gain K and the new covariance for covariance p. A function of
  /// p and the sensor alone (the measurement does not enter), so filters with the same P bit for bit get
  /// the same Gain bit for bit and a caller may reuse one.
  struct Gain {
    Eigen::Matrix<double, N, M> k;
    StateCov p;
  };

  /// Computes the Gain for covariance p. False when the innovation covariance is not positive definite or
  /// the new covariance would not be finite. A covariance with the pattern of structured_gain() takes it;
  /// every other one dense_gain(). Both give the same bits.
  static bool gain(const StateCov& p, const Sensor& o, Gain& out) noexcept {
    if constexpr (N == 10 && M == 7) {
      if (structured_gain(p, o, out)) return true;
    }
    return dense_gain(p, o, out);
  }

  /// gain() for a covariance whose only off-diagonal non-zeros pair a measured entry (index < M) with an
  /// unmeasured one, each entry in at most one pair: a constant-velocity filter's P grown from diagonal
  /// P0 and Q (position i and its velocity), observed by H = [I 0] with a diagonal R. Then S is diagonal,
  /// LDLT's pivoting, solves and updates only move or add exact zeros, and K = P H^T S^-1 is P's column
  /// over S's diagonal. Every entry of the Joseph products has at most two non-zero terms, and of K R K^T
  /// one. A sum from +0 is never -0 (x + -x is +0), so zero terms change none of its partial sums, and two
  /// terms add the same way in either order: each entry equals the dense kernels' own sum (its last step,
  /// adding K R K^T's term, is taken as they take it). False, with `out` unspecified, when the pattern does
  /// not hold, S's diagonal is not a normal positive number or a value is not finite (the dense path then
  /// decides, as it decides any non-finite case). N = 10, M = 7 only: the filter's tests hold it to
  /// Eigen's expression bit for bit there.
  static bool structured_gain(const StateCov& p, const Sensor& o, Gain& out) noexcept {
    if (!o.leading || !o.diagonal || !p.allFinite()) return false;
    // The pairs are the non-zeros of P's measured rows and unmeasured columns, at most one in each row and
    // column and mirrored across the diagonal; P's other non-zeros are the diagonal's.
    std::array<int, N> partner;
    partner.fill(-1);
    Eigen::Index paired = 0;
    for (int j = M; j < N; ++j) {
      for (int i = 0; i < M; ++i) {
        if (p(i, j) == 0.0) continue;
        if (partner[i] >= 0 || partner[j] >= 0 || p(j, i) == 0.0) return false;
        partner[i] = j;
        partner[j] = i;
        paired += 2;
      }
    }
    if ((p.array() != 0.0).count() != (p.diagonal().array() != 0.0).count() + paired) return false;
    // K: column j is (P(:, j) + 0.0) / S(j, j), +0 where P is zero. (Zeroed a column at a time: one zeroing
    // of the whole matrix becomes a `rep stos`, whose start-up costs more than the column stores.)
    Eigen::Matrix<double, N, M>& k = out.k;
    for (int j = 0; j < M; ++j) k.col(j).setZero();
    for (int j = 0; j < M; ++j) {
      const double s = p(j, j) + o.r(j, j);
      if (!(s > std::numeric_limits<double>::min()) || !std::isfinite(s)) return false;  // as the solve takes D
      k(j, j) = (p(j, j) + 0.0) / s;
      if (partner[j] >= 0) k(partner[j], j) = (p(partner[j], j) + 0.0) / s;
    }
    if (!k.allFinite()) return false;
    // Row i of I - K H: (i, 1 - K(i, i)) for a measured i; (i, 1) and (partner, 0 - K(i, partner)) for an
    // unmeasured one. measured[i]: the column of K's one non-zero in row i, or -1.
    struct Term {
      int col;  ///< -1: no term
      double value;
    };
    constexpr Term kNoTerm{-1, 0.0};
    std::array<std::array<Term, 2>, N> ikh;  // every entry written below, none defaulted first
    std::array<int, N> measured;
    for (int i = 0; i < N; ++i) {
      if (i < M) {
        ikh[i] = {Term{i, 1.0 - k(i, i)}, kNoTerm};
        measured[i] = i;
      } else {
        ikh[i] = {Term{i, 1.0}, partner[i] >= 0 ? Term{partner[i], 0.0 - k(i, partner[i])} : kNoTerm};
        measured[i] = partner[i];
      }
    }
    // (I - K H) P, whose row i is non-zero at i and partner(i) only.
    std::array<std::array<double, 2>, N> ip;  // (i, i) and (i, partner(i)); only those are written and read
    for (int i = 0; i < N; ++i) {
      for (int e = 0; e < 2; ++e) {
        const int j = e == 0 ? i : partner[i];
        if (j < 0) continue;
        double sum = 0.0;
        for (const Term& t : ikh[i]) {
          if (t.col >= 0) sum += t.value * p(t.col, j);
        }
        if (!std::isfinite(sum)) return false;
        ip[i][e] = sum;
      }
    }
    const auto ip_at = [&](int i, int q) { return q == i ? ip[i][0] : q == partner[i] ? ip[i][1] : 0.0; };
    // That times (I - K H)^T, plus K R K^T.
    StateCov& p_new = out.p;
    for (int j = 0; j < N; ++j) p_new.col(j).setZero();
    for (int i = 0; i < N; ++i) {
      for (const int j : {i, partner[i]}) {
        if (j < 0) continue;
        double sum = 0.0;
        for (const Term& t : ikh[j]) {
          if (t.col >= 0) sum += ip_at(i, t.col) * t.value;
        }
        double krk = 0.0;
        if (const int q = measured[i]; q >= 0 && q == measured[j]) {
          const double kr = k(i, q) * o.r(q, q) + 0.0;
          if (!std::isfinite(kr)) return false;
          krk += kr * k(j, q);
        }
        p_new(i, j) = sum + krk;
      }
    }
    return p_new.allFinite();
  }

  /// gain() by the general products, for any covariance and sensor.
  static bool dense_gain(const StateCov& p, const Sensor& o, Gain& out) noexcept {
    const Observation& h = o.h;
    const MeasurementCov& r = o.r;
    const bool leading = o.leading;
    const MeasurementCov s =
        leading ? MeasurementCov(p.template topLeftCorner<M, M>() + r) : MeasurementCov(h * p * h.transpose() + r);
    const Eigen::Matrix<double, N, M> pht = leading
                                                ? Eigen::Matrix<double, N, M>(p.template leftCols<M>().array() + 0.0)
                                                : Eigen::Matrix<double, N, M>(p * h.transpose());
    // K = P H^T S^-1  <=>  S K^T = H P^T = (P H^T)^T  (S and P symmetric)
    Eigen::Matrix<double, N, M>& k = out.k;
    k = pht;
    if constexpr (M == 7) {  // the box measurement: Eigen's LDLT replayed without its blocked kernels
      detail::OrderedLdlt<M> ldlt;
      if (!ldlt.compute(s)) return false;
      ldlt.solve_transposed(k);
    } else {
      const Eigen::LDLT<MeasurementCov> ldlt(s);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
      k = ldlt.solve(pht.transpose()).transpose();
    }
    StateCov i_kh = StateCov::Identity();
    if (leading) {
      i_kh.template leftCols<M>() -= k;
    } else {
      i_kh -= k * h;
    }
    StateCov& p_new = out.p;
    if constexpr (N == 10 && M == 7) {
      // The same sums as Eigen's general product kernel, in its order, without its packing.
      StateCov ip;
      Eigen::Matrix<double, N, M> kr;
      kernel_ordered_product<false>(i_kh, p, ip);
      kernel_ordered_product<false>(k, r, kr);
      kernel_ordered_product<false>(ip, i_kh.transpose(), p_new);
      kernel_ordered_product<true>(kr, k.transpose(), p_new);
    } else {
      p_new = i_kh * p * i_kh.transpose() + k * r * k.transpose();
    }
    return p_new.allFinite();
  }

  /// The state half of an update with a Gain computed for this filter's covariance (by gain(p(), ...)):
  /// x <- x + K (z - H x), P <- the Gain's. False, leaving the filter unchanged, when x would not be finite.
  bool apply(const Measurement& z, const Sensor& o, const Gain& g) noexcept {
    if (!corrected_state(x_, z, o, g.k)) return false;
    p_ = g.p;
    return true;
  }

  /// apply()'s state half with the gain K alone: x <- x + K (z - H x). False, leaving x unchanged, when the
  /// result would not be finite.
  static bool corrected_state(State& x,
                              const Measurement& z,
                              const Sensor& o,
                              const Eigen::Matrix<double, N, M>& k) noexcept {
    const Measurement y =
        o.leading ? Measurement(z - (x.template head<M>().array() + 0.0).matrix()) : Measurement(z - o.h * x);
    const State x_new = x + k * y;
    if (!x_new.allFinite()) return false;
    x = x_new;
    return true;
  }

  /// Squared Mahalanobis distance of measurement z from the predicted measurement H x under S = HPH^T+R.
  /// `residual` lets the caller adjust the raw residual z - Hx (e.g. wrap an angle) before it is used.
  template <typename ResidualFn>
  [[nodiscard]] double mahalanobis_squared(const Measurement& z,
                                           const Observation& h,
                                           const MeasurementCov& r,
                                           ResidualFn&& residual) const noexcept {
    Measurement y = z - h * x_;
    residual(y);
    const Eigen::LDLT<MeasurementCov> ldlt(innovation_covariance(h, r));
    return y.dot(ldlt.solve(y));
  }

  [[nodiscard]] const State& x() const noexcept { return x_; }
  [[nodiscard]] State& x() noexcept { return x_; }
  [[nodiscard]] const StateCov& p() const noexcept { return p_; }

 private:
  /// For F = I plus entries F(i, j) = 1 (i != j) where row i has at most one such entry and no j is itself
  /// an i (the constant-velocity transitions: position += velocity): the number of (i, j) pairs, written
  /// to `out`. -1 for any other F.
  static int unit_couplings(const StateCov& f, std::array<std::pair<int, int>, N>& out) noexcept {
    int n = 0;
    std::array<bool, N> target{}, source{};
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k < N; ++k) {
        const double v = f(i, k);
        if (k == i) {
          if (v != 1.0) return -1;
        } else if (v != 0.0) {
          if (v != 1.0 || target[i]) return -1;
          target[i] = source[k] = true;
          out[n++] = {i, k};
        }
      }
    }
    for (int i = 0; i < N; ++i) {
      if (target[i] && source[i]) return -1;
    }
    return n;
  }

  /// out = a * b (Accumulate: out += a * b) rounded exactly as Eigen 3.4's general product kernel (SSE2
  /// build) rounds the 10-row products of update(): each entry a sum from +0 over the inner index in order,
  /// then added to the destination (0 when assigning), except that in a 10-deep product rows 8 and 9 of
  /// the columns in full blocks of 4 (the kernel's one-packet path) alternate two partial sums over the
  /// first 8 terms and then add the rest in order. The filter's property test holds this to Eigen's own
  /// expression bit for bit (AB3DMOT's printed output is that sensitive), so another Eigen or an AVX build
  /// fails that test rather than drifting silently.
  template <bool Accumulate, typename A, typename B, typename Out>
  static void kernel_ordered_product(const A& a, const B& b, Out& out) noexcept {
    constexpr int kRows = Out::RowsAtCompileTime;
    constexpr int kDepth = A::ColsAtCompileTime;
    constexpr int kCols = Out::ColsAtCompileTime;
    constexpr int kFullCols = kCols / 4 * 4;
    for (int j = 0; j < kCols; ++j) {
      Eigen::Matrix<double, kRows, 1> acc = Eigen::Matrix<double, kRows, 1>::Zero();
      for (int q = 0; q < kDepth; ++q) acc += a.col(q) * b(q, j);
      if constexpr (kDepth >= 8 && kRows > 8) {
        if (j < kFullCols) {
          for (int i = 8; i < kRows; ++i) {
            double even = 0.0, odd = 0.0;
            for (int q = 0; q < 8; q += 2) {
              even += a(i, q) * b(q, j);
              odd += a(i, q + 1) * b(q + 1, j);
            }
            double sum = even + odd;
            for (int q = 8; q < kDepth; ++q) sum += a(i, q) * b(q, j);
            acc(i) = sum;
          }
        }
      }
      if constexpr (Accumulate) {
        out.col(j) += acc;
      } else {
        out.col(j) = acc.array() + 0.0;
      }
    }
  }

  /// True when H = [I 0]: the measurement is the leading M entries of the state.
  static bool observes_leading(const Observation& h) noexcept {
    return h.template leftCols<M>().isIdentity(0.0) && h.template rightCols<N - M>().isZero(0.0);
  }

  State x_ = State::Zero();
  StateCov p_ = StateCov::Identity();
};

}  // namespace mot3d
