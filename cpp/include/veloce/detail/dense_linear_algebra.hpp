#pragma once
//! The small dense linear algebra of veloce-rt, written once (docs/architecture.md, "Numeric
//! pieces"): the 4×4 LU with partial pivoting (forward kinematics, Ẋ = A⁻¹Bq̇), the Cholesky
//! factorization LLᵀ (the model's M_c, the box QP's scaled Hessian), the LDLᵀ factorization
//! without square roots (the box QP's Newton steps on the free block), and the cheap upper
//! bound on λ_max of a symmetric matrix (the Lipschitz constant of the parameterized problem).
//!
//! Hand-written loops rather than Eigen's decompositions: on 4×4 and on the fixed-capacity
//! decision matrices Eigen runs its generic blocked code, several times the instructions, and
//! the Cholesky must also run on forward-mode AD scalars. Everything is noexcept, on the stack,
//! with no heap: these run on the real-time path. The order of every sum is part of the
//! contract (the closed loop amplifies rounding-level differences through the encoder
//! quantization; python/tests/test_golden_figures.py checks the figures exactly).

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <veloce/types.hpp>

namespace veloce::detail {

//! The value of a scalar: itself for double, .value() for an AD scalar. Tests on a factor's
//! entries look at values only.
inline double value_of(double x) { return x; }
template <class S>
double value_of(const S& x) {
  return x.value();
}

// --- LU, 4×4 -----------------------------------------------------------------------------

//! The LU factors of a 4x4 matrix by Gaussian elimination with partial pivoting: the
//! operations of Eigen's PartialPivLU (same pivots, same divisions, the same order of every
//! sum, so the same bits) written out for 4x4, where Eigen runs its generic loops. Factored
//! once, the matrix serves several right-hand sides (forward kinematics: the Newton steps
//! and Ẋ = A⁻¹Bq̇ of later steps at the same pose).
struct Lu4 {
  Mat4 lu = Mat4::Identity();  //!< unit L below the diagonal, U on and above it
  std::array<int, 3> swaps{};  //!< row swapped with row k at elimination step k
};

inline void lu4_factor(const Mat4& A, Lu4& f) noexcept {
  f.lu = A;
  Mat4& M = f.lu;
  for (int k = 0; k < 3; ++k) {  // the last pivot needs no elimination
    int pivot = k;
    double best = std::abs(M(k, k));
    for (int i = k + 1; i < 4; ++i) {
      const double v = std::abs(M(i, k));
      if (v > best) {
        best = v;
        pivot = i;
      }
    }
    f.swaps[k] = pivot;
    if (best != 0.0) {
      if (pivot != k) M.row(k).swap(M.row(pivot));
      for (int i = k + 1; i < 4; ++i) M(i, k) /= M(k, k);
    }
    for (int i = k + 1; i < 4; ++i) {
      for (int j = k + 1; j < 4; ++j) M(i, j) -= M(i, k) * M(k, j);
    }
  }
}

//! x with A x = b from the factors. A singular A gives non-finite entries, as PartialPivLU
//! does; callers test allFinite().
inline Vec4 lu4_solve(const Lu4& f, Vec4 b) noexcept {
  const Mat4& A = f.lu;
  for (int k = 0; k < 3; ++k) std::swap(b[k], b[f.swaps[k]]);
  // L y = P b and U x = y row by row, each row's sum split in halves as Eigen's unrolled
  // triangular solve adds it: a + (b + c) for three terms.
  b[1] -= A(1, 0) * b[0];
  b[2] -= A(2, 0) * b[0] + A(2, 1) * b[1];
  b[3] -= A(3, 0) * b[0] + (A(3, 1) * b[1] + A(3, 2) * b[2]);
  b[3] /= A(3, 3);
  b[2] -= A(2, 3) * b[3];
  b[2] /= A(2, 2);
  b[1] -= A(1, 2) * b[2] + A(1, 3) * b[3];
  b[1] /= A(1, 1);
  b[0] -= A(0, 1) * b[1] + (A(0, 2) * b[2] + A(0, 3) * b[3]);
  b[0] /= A(0, 0);
  return b;
}

//! det A from its factors (the product of U's diagonal, signed by the row swaps).
inline double lu4_determinant(const Lu4& f) noexcept {
  double det = f.lu(0, 0) * f.lu(1, 1) * f.lu(2, 2) * f.lu(3, 3);
  for (int k = 0; k < 3; ++k) {
    if (f.swaps[k] != k) det = -det;
  }
  return det;
}

//! Solves A x = b (lu4_factor then lu4_solve): about 200 instructions against Eigen's 690.
inline Vec4 solve4(const Mat4& A, const Vec4& b) noexcept {
  Lu4 f;
  lu4_factor(A, f);
  return lu4_solve(f, b);
}

// --- Cholesky LLᵀ ------------------------------------------------------------------------

//! The Cholesky factor L (lower, zero above the diagonal, n × n) of the symmetric matrix with
//! entries entry(i, j) (read for j ≤ i only: callers pass a scaled or mirrored matrix without
//! forming it). False when a pivot is not positive (not numerically definite).
//!
//! kReciprocal: one division per column (1 / L_jj, stored in inv_diag when given) and products
//! below the diagonal, where the divisions' latency dominates (the box QP); otherwise every
//! entry below the diagonal is divided by L_jj (the model's M_c, whose rounding the plant and
//! the golden figures were recorded with).
template <bool kReciprocal, class S, class Entry, class Factor, class Diagonal = Factor>
bool cholesky_factor(int n, const Entry& entry, Factor& L, Diagonal* inv_diag = nullptr) {
  using std::sqrt;
  // Unrolled for the fixed sizes (4 and 8): GCC leaves these triangular nests rolled.
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) {
    S d = entry(j, j);
#pragma GCC unroll 8
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(value_of(d) > 0.0)) return false;
    L(j, j) = sqrt(d);
    if constexpr (kReciprocal) {
      const S inv = 1.0 / L(j, j);
      if (inv_diag != nullptr) (*inv_diag)(j, j) = inv;
#pragma GCC unroll 8
      for (int i = j + 1; i < n; ++i) {
        S v = entry(i, j);
#pragma GCC unroll 8
        for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
        L(i, j) = v * inv;
      }
    } else {
#pragma GCC unroll 8
      for (int i = j + 1; i < n; ++i) {
        S v = entry(i, j);
#pragma GCC unroll 8
        for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
        L(i, j) = v / L(j, j);
      }
    }
  }
  return true;
}

//! Cholesky factor L (lower) of a symmetric positive definite 4x4 matrix. False when not SPD.
template <class S>
bool cholesky4(const Mat4T<S>& A, Mat4T<S>& L) {
  L.setZero();
  return cholesky_factor<false, S>(4, [&](int i, int j) -> const S& { return A(i, j); }, L);
}

//! Solves L L^T x = b in place.
template <class S>
void cholesky4_solve(const Mat4T<S>& L, Vec4T<S>& x) {
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < i; ++k) x[i] -= L(i, k) * x[k];
    x[i] /= L(i, i);
  }
  for (int i = 3; i >= 0; --i) {
    for (int k = i + 1; k < 4; ++k) x[i] -= L(k, i) * x[k];
    x[i] /= L(i, i);
  }
}

//! Solves L Lᵀ X = R in place for every column of R at once, with the reciprocals of L's
//! diagonal: 4 divisions instead of 4 per column (where the divisions' latency, not their
//! count, was the cost: the N_p = 1 step's input-affine acceleration).
template <int Cols>
void cholesky4_solve_columns(const Mat4& L, Eigen::Matrix<double, 4, Cols>& R) noexcept {
  const Vec4 inv = L.diagonal().cwiseInverse();
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
#pragma GCC unroll 4
    for (int k = 0; k < i; ++k) R.row(i) -= L(i, k) * R.row(k);
    R.row(i) *= inv[i];
  }
#pragma GCC unroll 4
  for (int i = 3; i >= 0; --i) {
#pragma GCC unroll 4
    for (int k = i + 1; k < 4; ++k) R.row(i) -= L(k, i) * R.row(k);
    R.row(i) *= inv[i];
  }
}

// --- LDLᵀ --------------------------------------------------------------------------------

//! The LDLᵀ factors of an m × m symmetric matrix (m ≤ Capacity) on the stack: one division per
//! coordinate and no square root, for the solves whose factorization is used once.
template <int Capacity>
struct Ldlt {
  double L[Capacity][Capacity];  //!< the unit lower factor, below the diagonal
  double W[Capacity][Capacity];  //!< W(i, j) = L(i, j) · D_j
  double inv_diag[Capacity];     //!< 1 / D_j
  int m = 0;
};

//! Factors the matrix with entries entry(i, j) (read for j ≤ i). False when a pivot D_j is not
//! positive (not numerically definite).
template <int Capacity, class Entry>
bool ldlt_factor(int m, const Entry& entry, Ldlt<Capacity>& f) noexcept {
  f.m = m;
  for (int j = 0; j < m; ++j) {
    double dj = entry(j, j);
    for (int k = 0; k < j; ++k) dj -= f.L[j][k] * f.W[j][k];
    if (!(dj > 0.0)) return false;
    f.inv_diag[j] = 1.0 / dj;
    for (int i = j + 1; i < m; ++i) {
      double v = entry(i, j);
      for (int k = 0; k < j; ++k) v -= f.L[i][k] * f.W[j][k];
      f.W[i][j] = v;
      f.L[i][j] = v * f.inv_diag[j];
    }
  }
  return true;
}

//! Solves L D Lᵀ y = y in place (y: m entries).
template <int Capacity>
void ldlt_solve(const Ldlt<Capacity>& f, double* y) noexcept {
  const int m = f.m;
  for (int i = 0; i < m; ++i) {
    double v = y[i];
    for (int k = 0; k < i; ++k) v -= f.L[i][k] * y[k];
    y[i] = v;
  }
  for (int i = m - 1; i >= 0; --i) {
    double v = y[i] * f.inv_diag[i];
    for (int k = i + 1; k < m; ++k) v -= f.L[k][i] * y[k];
    y[i] = v;
  }
}

// --- λ_max -------------------------------------------------------------------------------

//! Upper bound on λ_max of a symmetric matrix: min of the Gershgorin bound and the Frobenius
//! norm, both valid, both cheap (no eigenvalue iteration on the real-time path).
template <class M>
double symmetric_lambda_max_bound(const M& A) noexcept {
  return std::min(A.cwiseAbs().rowwise().sum().maxCoeff(), A.norm());
}

}  // namespace veloce::detail
