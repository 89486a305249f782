#include "riskspace/linalg.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace riskspace {

ThinSvd::ThinSvd(int max_rows, int cols)
    : max_rows_(max_rows),
      n_(cols),
      A_(std::max(max_rows, cols), cols),
      beta_(cols),
      heads_(cols),
      sigma_(cols),
      V_(cols, cols),
      work_(std::max(max_rows, cols)) {
  assert(cols <= kMaxDof);
  Ur_.resize(0, 0);
  Vr_.resize(0, 0);
}

namespace {

// In-place Householder QR of the leading rows x cols block of A (rows >= cols): on return the upper
// triangle holds R and column j below the diagonal holds the reflector v_j (with v_j[j] implicit in
// `head`), H_j = I - beta_j v_j v_jᵀ.
void householder(Eigen::MatrixXd& A, int rows, int cols, Eigen::VectorXd& beta, Eigen::VectorXd& head) {
  for (int j = 0; j < cols; ++j) {
    const int tail = rows - j - 1;  // entries below the diagonal
    const double x0 = A(j, j);
    const double tail2 = tail > 0 ? A.col(j).segment(j + 1, tail).squaredNorm() : 0.0;
    const double norm2 = x0 * x0 + tail2;
    const double norm = std::sqrt(norm2);
    // A column of norm below 1e-150 is taken as zero (no reflection; R keeps it, its tail is dropped: an
    // error below 1e-150): for such columns vᵀv is subnormal or underflows, and 2 / vᵀv overflows to inf,
    // which made U and the law's command NaN.
    if (!(norm2 >= 1e-300)) {
      beta[j] = 0.0;
      head[j] = 0.0;
      continue;
    }
    const double alpha = x0 > 0 ? -norm : norm;
    const double v0 = x0 - alpha;
    const double vtv = tail2 + v0 * v0;
    beta[j] = vtv > 0 ? 2.0 / vtv : 0.0;
    head[j] = v0;
    // Apply to the remaining columns: A(:, c) -= beta v (vᵀ A(:, c)).
    for (int c = j + 1; c < cols; ++c) {
      double dot = v0 * A(j, c);
      if (tail > 0) dot += A.col(j).segment(j + 1, tail).dot(A.col(c).segment(j + 1, tail));
      const double s = beta[j] * dot;
      A(j, c) -= s * v0;
      if (tail > 0) A.col(c).segment(j + 1, tail) -= s * A.col(j).segment(j + 1, tail);
    }
    A(j, j) = alpha;  // R's diagonal; the reflector's tail stays below it
  }
}

// x <- H_j x for the reflector stored in column j (x has `rows` entries).
template <class Vec>
void reflect(const Eigen::MatrixXd& A, const Eigen::VectorXd& beta, const Eigen::VectorXd& head, int rows, int j, Vec&& x) {
  if (beta[j] == 0.0) return;
  const int tail = rows - j - 1;
  double dot = head[j] * x[j];
  if (tail > 0) dot += A.col(j).segment(j + 1, tail).dot(x.segment(j + 1, tail));
  const double s = beta[j] * dot;
  x[j] -= s * head[j];
  if (tail > 0) x.segment(j + 1, tail) -= s * A.col(j).segment(j + 1, tail);
}

}  // namespace

namespace {

// One-sided Jacobi: rotates the columns of B (and W) until they are orthogonal. Returns the sweeps used.
template <class M>
int hestenes(M& B, M& W, int k, int max_sweeps) {
  int sweep = 0;
  for (; sweep < max_sweeps; ++sweep) {
    bool rotated = false;
    for (int i = 0; i < k - 1; ++i)
      for (int j = i + 1; j < k; ++j) {
        double a = 0, b = 0, g = 0;
        for (int r = 0; r < k; ++r) {
          a += B(r, i) * B(r, i);
          b += B(r, j) * B(r, j);
          g += B(r, i) * B(r, j);
        }
        if (g == 0.0 || std::abs(g) <= 1e-15 * std::sqrt(a * b)) continue;
        rotated = true;
        const double zeta = (b - a) / (2 * g);
        const double t = (zeta >= 0 ? 1.0 : -1.0) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
        const double c = 1 / std::sqrt(1 + t * t), s = c * t;
        for (int r = 0; r < k; ++r) {
          const double bi = B(r, i), bj = B(r, j);
          B(r, i) = c * bi - s * bj;
          B(r, j) = s * bi + c * bj;
          const double wi = W(r, i), wj = W(r, j);
          W(r, i) = c * wi - s * wj;
          W(r, j) = s * wi + c * wj;
        }
      }
    if (!rotated) return sweep + 1;
  }
  return sweep;
}

// The same sweeps at a compile-time size K (short contiguous columns: unrolled and vectorized), in
// round-robin order: each round rotates K/2 disjoint column pairs, so their rotation angles (a chain of
// square roots and divisions each, which is what a sweep's time is spent on) are computed independently
// and overlap in the pipeline. Every pair is visited once per sweep, as in the cyclic order; the
// convergence test is the same (|g| <= 1e-15 sqrt(a b), compared squared), on column norms recomputed at
// every round.
template <int K>
struct RoundRobin {
  static constexpr int N = K + (K & 1);  // an odd K gets a bye column, index K
  static constexpr int kRounds = N - 1, kPairs = N / 2;
  int i[kRounds][kPairs], j[kRounds][kPairs];
  constexpr RoundRobin() : i(), j() {
    for (int r = 0; r < kRounds; ++r)
      for (int p = 0; p < kPairs; ++p) {
        // The circle method: column N-1 stays, the others turn by one each round.
        const int a = p == 0 ? N - 1 : (r + p) % (N - 1);
        const int b = (r + N - 1 - p) % (N - 1);
        i[r][p] = a < b ? a : b;
        j[r][p] = a < b ? b : a;
      }
  }
};

template <int K, class M>
int hestenesFixed(M& Bd, M& Wd, int max_sweeps) {
  using Mat = Eigen::Matrix<double, K, K>;
  static constexpr RoundRobin<K> order{};
  constexpr int P = RoundRobin<K>::kPairs;
  // B and W are K x K (col-major, contiguous): work on them in place at the fixed size.
  assert(Bd.rows() == K && Bd.cols() == K && Wd.rows() == K && Wd.cols() == K);
  Eigen::Map<Mat> B(Bd.data()), W(Wd.data());
  int sweep = 0;
  bool converged = false;
  for (; sweep < max_sweeps && !converged; ++sweep) {
    converged = true;
    for (int r = 0; r < RoundRobin<K>::kRounds; ++r) {
      double c[P], sn[P];
      bool rot[P];
      for (int p = 0; p < P; ++p) {
        const int i = order.i[r][p], j = order.j[r][p];
        rot[p] = false;
        if (j >= K) continue;  // the bye
        const double a = B.col(i).squaredNorm(), b = B.col(j).squaredNorm(), g = B.col(i).dot(B.col(j));
        if (g == 0.0 || g * g <= 1e-30 * (a * b)) continue;
        rot[p] = true;
        const double zeta = (b - a) / (2 * g);
        const double t = (zeta >= 0 ? 1.0 : -1.0) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
        c[p] = 1 / std::sqrt(1 + t * t);
        sn[p] = c[p] * t;
      }
      for (int p = 0; p < P; ++p) {
        if (!rot[p]) continue;
        converged = false;
        const int i = order.i[r][p], j = order.j[r][p];
        const Eigen::Matrix<double, K, 1> bi = B.col(i), wi = W.col(i);
        B.col(i) = c[p] * bi - sn[p] * B.col(j);
        B.col(j) = sn[p] * bi + c[p] * B.col(j);
        W.col(i) = c[p] * wi - sn[p] * W.col(j);
        W.col(j) = sn[p] * wi + c[p] * W.col(j);
      }
    }
  }
  return sweep;
}

template <class M>
int jacobi(M& B, M& W, int k, int max_sweeps) {
  switch (k) {
    case 1: return 1;  // one column: nothing to rotate
    case 2: return hestenesFixed<2>(B, W, max_sweeps);
    case 3: return hestenesFixed<3>(B, W, max_sweeps);
    case 4: return hestenesFixed<4>(B, W, max_sweeps);
    case 5: return hestenesFixed<5>(B, W, max_sweeps);
    case 6: return hestenesFixed<6>(B, W, max_sweeps);
    case 7: return hestenesFixed<7>(B, W, max_sweeps);
    default: return hestenes(B, W, k, max_sweeps);
  }
}

}  // namespace

void ThinSvd::compute(const Eigen::Ref<const RowMatrix>& J, int m, bool same_rows) {
  assert(m <= max_rows_ && J.cols() == n_);
  const bool warm = same_rows && m == prev_m_ && m > 0;
  m_ = m;
  k_ = std::min(m, n_);
  prev_m_ = m;
  sweeps_ = 0;
  if (k_ == 0) return;
  transposed_ = m < n_;
  const int rows = transposed_ ? n_ : m, cols = transposed_ ? m : n_;
  if (transposed_) A_.topLeftCorner(n_, m) = J.topRows(m).transpose();
  else A_.topLeftCorner(m, n_) = J.topRows(m);
  householder(A_, rows, cols, beta_, heads_);
  // The k x k problem: R (tall) or Rᵀ (wide), times the previous right vectors when warm.
  Small T(k_, k_);
  T.setZero();
  for (int r = 0; r < k_; ++r)
    for (int c = r; c < k_; ++c) {
      if (transposed_) T(c, r) = A_(r, c);
      else T(r, c) = A_(r, c);
    }
  if (warm) {
    B_.resize(k_, k_);
    B_.noalias() = T * Vr_;  // Vr_ holds last cycle's right vectors of the k x k problem
  } else {
    B_ = T;
    Vr_.setIdentity(k_, k_);
  }
  sweeps_ = jacobi(B_, Vr_, k_, kMaxSweeps);
  // Singular values are the column norms; sort them in decreasing order.
  for (int i = 0; i < k_; ++i) sigma_[i] = B_.col(i).norm();
  for (int i = 0; i < k_; ++i) {
    int best = i;
    for (int j = i + 1; j < k_; ++j)
      if (sigma_[j] > sigma_[best]) best = j;
    if (best != i) {
      std::swap(sigma_[i], sigma_[best]);
      B_.col(i).swap(B_.col(best));
      Vr_.col(i).swap(Vr_.col(best));
    }
  }
  // U of the small problem: normalized columns; vanishing ones completed to an orthonormal basis.
  Ur_.resize(k_, k_);
  const double tiny = 1e-300 + 1e-15 * sigma_[0];
  for (int i = 0; i < k_; ++i) {
    if (sigma_[i] > tiny) {
      Ur_.col(i) = B_.col(i) / sigma_[i];
      continue;
    }
    for (int e = 0; e < k_; ++e) {  // Gram-Schmidt from the unit vectors
      Ur_.col(i).setZero();
      Ur_(e, i) = 1.0;
      for (int j = 0; j < i; ++j) Ur_.col(i) -= Ur_.col(j) * Ur_.col(j).dot(Ur_.col(i));
      const double nn = Ur_.col(i).norm();
      if (nn > 0.5) {
        Ur_.col(i) /= nn;
        break;
      }
    }
  }
  if (transposed_) {
    // V = Q [W; 0]: apply the reflectors in reverse to each column.
    for (int c = 0; c < k_; ++c) {
      auto v = V_.col(c);
      v.setZero();
      v.head(k_) = Vr_.col(c);
      for (int j = cols - 1; j >= 0; --j) reflect(A_, beta_, heads_, rows, j, v);
    }
  } else {
    V_.topLeftCorner(n_, k_) = Vr_;
  }
}

void ThinSvd::applyUt(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> out) const {
  assert(y.size() >= m_ && out.size() >= k_);
  if (k_ == 0) return;
  if (transposed_) {
    out.head(k_).noalias() = Ur_.transpose() * y.head(m_);
    return;
  }
  // Qᵀ y = H_{n-1} ... H_0 y; then U_rᵀ times its first n entries.
  work_.head(m_) = y.head(m_);
  for (int j = 0; j < n_; ++j) reflect(A_, beta_, heads_, m_, j, work_);
  out.head(k_).noalias() = Ur_.transpose() * work_.head(n_);
}

void ThinSvd::U(Eigen::Ref<Eigen::MatrixXd> out) const {
  if (k_ == 0) return;
  if (transposed_) {
    out.topLeftCorner(m_, k_) = Ur_;
    return;
  }
  for (int c = 0; c < k_; ++c) {
    work_.head(m_).setZero();
    work_.head(n_) = Ur_.col(c);
    for (int j = n_ - 1; j >= 0; --j) reflect(A_, beta_, heads_, m_, j, work_);
    out.col(c).head(m_) = work_.head(m_);
  }
}

}  // namespace riskspace
