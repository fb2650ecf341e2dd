#include "luxfield/basis/dual.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {
namespace {

// Integral over [0, h] of (t^m)^(q) (t^m')^(q) dt: the Gram matrix of the q-th derivatives of
// the monomials on one piece.
double monomialGram(int m, int mp, int q, double h) {
  if (m < q || mp < q) return 0;
  double cm = 1, cmp = 1;  // falling factorials m (m-1) ... (m-q+1)
  for (int i = 0; i < q; ++i) {
    cm *= m - i;
    cmp *= mp - i;
  }
  const int power = m + mp - 2 * q + 1;
  return cm * cmp * std::pow(h, power) / power;
}

// d^q/dt^q of t^m at t.
double monomialDerivative(int m, int q, double t) {
  if (m < q) return 0;
  double c = 1;
  for (int i = 0; i < q; ++i) c *= m - i;
  return c * std::pow(t, m - q);
}

}  // namespace

double biorthogonalityError(const PiecewisePolynomial& f, const PiecewisePolynomial& g) {
  const auto [f0, f1] = f.support();
  const auto [g0, g1] = g.support();
  const int points = (f.degree() + g.degree()) / 2 + 2;
  double worst = 0;
  // Shifts k whose g(x - k) overlaps f: g0 + k < f1 and g1 + k > f0.
  for (long k = static_cast<long>(std::floor(f0 - g1)); k <= static_cast<long>(std::ceil(f1 - g0));
       ++k) {
    const double kk = static_cast<double>(k);
    std::vector<double> br = f.breaks();
    for (double b : g.breaks()) br.push_back(b + kk);
    const double value =
        integratePiecewise([&](double x) { return f(x) * g(x - kk); }, std::max(f0, g0 + kk),
                           std::min(f1, g1 + kk), br, points);
    worst = std::max(worst, std::abs(value - (k == 0 ? 1.0 : 0.0)));
  }
  return worst;
}

double partitionOfUnityError(const PiecewisePolynomial& f, int samples) {
  const auto [lo, hi] = f.support();
  double worst = 0;
  for (int i = 0; i < samples; ++i) {
    const double x = static_cast<double>(i) / samples;
    double sum = 0;
    for (long k = static_cast<long>(std::floor(x - hi)); k <= static_cast<long>(std::ceil(x - lo));
         ++k)
      sum += f(x - static_cast<double>(k));
    worst = std::max(worst, std::abs(sum - 1));
  }
  return worst;
}

namespace {

void checkDualSpec(const DualSpec& spec) {
  const int N = spec.knotsPerUnit, p = spec.degree, r = spec.continuity;
  const double a = spec.halfWidth;
  if (N < 1 || N > 64) fail("dual: knots per grid step must be in [1, 64], got {}", N);
  if (p < 0 || p > 7) fail("dual: degree must be in [0, 7], got {}", p);
  if (r < -1 || r > p - 1)
    fail("dual: continuity C^{} is impossible for degree {} (use -1..{})", r, p,
         std::max(-1, p - 1));
  if (!(a > 0) || a > 16) fail("dual: support half-width must be in (0, 16] grid steps, got {}", a);
  const double aN = a * N;
  if (std::abs(aN - std::round(aN)) > 1e-9)
    fail("dual: support half-width {} is not a multiple of the knot spacing 1/{}", a, N);
}

// The dual's unknowns: on each of `pieces` knot intervals of [-a, a] the nc = degree + 1
// coefficients of a polynomial in the local coordinate; and the linear constraints on them.
struct DualProblem {
  int N, p, r, pieces, nc, unknowns;
  double a, h;
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> rhs;

  explicit DualProblem(const DualSpec& spec)
      : N(spec.knotsPerUnit), p(spec.degree), r(spec.continuity), a(spec.halfWidth) {
    pieces = 2 * static_cast<int>(std::lround(a * N));
    nc = p + 1;
    unknowns = pieces * nc;
    h = 1.0 / N;
  }
  int col(int piece, int k) const { return piece * nc + k; }
  double left(int piece) const { return -a + piece * h; }
  void addRow(Eigen::VectorXd row, double b) {
    rows.push_back(std::move(row));
    rhs.push_back(b);
  }

  // 1. Continuity C^r at every knot, including the two ends where the dual meets zero.
  void addContinuity() {
    for (int j = 0; j <= pieces; ++j)
      for (int q = 0; q <= r; ++q) {
        Eigen::VectorXd row = Eigen::VectorXd::Zero(unknowns);
        if (j > 0)
          for (int k = 0; k < nc; ++k) row[col(j - 1, k)] += monomialDerivative(k, q, h);
        if (j < pieces)
          for (int k = 0; k < nc; ++k) row[col(j, k)] -= monomialDerivative(k, q, 0);
        addRow(std::move(row), 0);
      }
  }

  // 2. Biorthogonality (Eq. 4): integral phiDual(x) phi(x - k) dx = delta_k for every shift
  //    that overlaps [-a, a]. Exact: Gauss-Legendre on pieces split at phi's breakpoints.
  void addBiorthogonality(const PiecewisePolynomial& phi) {
    const auto [p0, p1] = phi.support();
    const int gaussPoints = (p + phi.degree()) / 2 + 2;
    for (long k = static_cast<long>(std::floor(-a - p1)); k <= static_cast<long>(std::ceil(a - p0));
         ++k) {
      const double kk = static_cast<double>(k);
      if (p0 + kk >= a || p1 + kk <= -a) continue;
      Eigen::VectorXd row = Eigen::VectorXd::Zero(unknowns);
      for (int i = 0; i < pieces; ++i) {
        std::vector<double> br;
        for (double b : phi.breaks()) br.push_back(b + kk);
        for (int m = 0; m < nc; ++m)
          row[col(i, m)] =
              integratePiecewise([&](double x) { return std::pow(x - left(i), m) * phi(x - kk); },
                                 left(i), left(i) + h, br, gaussPoints);
      }
      addRow(std::move(row), k == 0 ? 1.0 : 0.0);
    }
  }

  // 3. Partition of unity: on each of the N knot intervals of [0, 1) the shifted pieces add up
  //    coefficient by coefficient (same local coordinate), and the sum must be 1 + 0 t + ...
  void addPartitionOfUnity() {
    const int offset = static_cast<int>(std::lround(a * N));  // -a = -offset * h
    for (int residue = 0; residue < N; ++residue)
      for (int m = 0; m < nc; ++m) {
        Eigen::VectorXd row = Eigen::VectorXd::Zero(unknowns);
        for (int i = 0; i < pieces; ++i)
          if (((i - offset) % N + N) % N == residue) row[col(i, m)] = 1;
        addRow(std::move(row), m == 0 ? 1.0 : 0.0);
      }
  }

  // The criterion's matrix: c^T Q c, Q the Gram matrix of the q-th derivatives.
  Eigen::MatrixXd criterion(int q) const {
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(unknowns, unknowns);
    for (int i = 0; i < pieces; ++i)
      for (int m = 0; m < nc; ++m)
        for (int mp = 0; mp < nc; ++mp) Q(col(i, m), col(i, mp)) = monomialGram(m, mp, q, h);
    return Q;
  }

  PiecewisePolynomial function(const Eigen::VectorXd& c) const {
    std::vector<double> breaks;
    std::vector<std::vector<double>> coeffs;
    for (int i = 0; i <= pieces; ++i) breaks.push_back(left(i));
    for (int i = 0; i < pieces; ++i) {
      std::vector<double> piece(static_cast<size_t>(nc));
      for (int m = 0; m < nc; ++m) {
        double v = c[col(i, m)];
        if (std::abs(v) < 1e-15) v = 0;
        piece[static_cast<size_t>(m)] = v;
      }
      coeffs.push_back(std::move(piece));
    }
    return PiecewisePolynomial(std::move(breaks), std::move(coeffs));
  }
};

// 4. All solutions: c = c0 + Z y, with c0 the minimum-norm particular solution and Z an
//    orthonormal basis of A's null space (SVD; rank-revealing, so redundant rows are fine).
struct ConstraintSolutions {
  Eigen::VectorXd c0;
  Eigen::MatrixXd Z;
  int rank = 0;
  double residual = 0;
};

ConstraintSolutions solveConstraints(const DualProblem& d) {
  Eigen::MatrixXd A(static_cast<long>(d.rows.size()), d.unknowns);
  Eigen::VectorXd b(static_cast<long>(d.rows.size()));
  for (size_t i = 0; i < d.rows.size(); ++i) {
    A.row(static_cast<long>(i)) = d.rows[i].transpose();
    b[static_cast<long>(i)] = d.rhs[i];
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double tol = 1e-11 * std::max(1.0, sigma.size() ? sigma[0] : 1.0);
  ConstraintSolutions out;
  while (out.rank < sigma.size() && sigma[out.rank] > tol) ++out.rank;
  out.c0 = Eigen::VectorXd::Zero(d.unknowns);
  for (int i = 0; i < out.rank; ++i)
    out.c0 += svd.matrixV().col(i) * (svd.matrixU().col(i).dot(b) / sigma[i]);
  out.residual = (A * out.c0 - b).cwiseAbs().maxCoeff();
  out.Z = svd.matrixV().rightCols(d.unknowns - out.rank);
  return out;
}

}  // namespace

DualSolution solveDual(const Basis1D& primal, const DualSpec& spec) {
  checkDualSpec(spec);
  DualProblem d(spec);
  const PiecewisePolynomial& phi = primal.function();
  d.addContinuity();
  d.addBiorthogonality(phi);
  if (spec.partitionOfUnity) d.addPartitionOfUnity();
  const ConstraintSolutions sol = solveConstraints(d);
  if (sol.residual > 1e-9)
    fail(
        "basis '{}': no dual exists with support [-{}, {}], degree {}, C^{}, {} knots per step "
        "(residual {:.2g}); widen the support, raise the degree or add knots",
        primal.name(), d.a, d.a, d.p, d.r, d.N, sol.residual);

  // 5. The criterion, minimised over the solutions.
  const int q = spec.criterion == DualCriterion::MinNorm  ? 0
                : spec.criterion == DualCriterion::Smooth ? 1
                                                          : 2;
  if (q > d.p && sol.Z.cols() > 0)
    fail("dual: criterion '{}' needs degree >= {}, got {}", toString(spec.criterion), q, d.p);
  const Eigen::MatrixXd Q = d.criterion(q);
  Eigen::VectorXd c = sol.c0;
  if (sol.Z.cols() > 0) {
    const Eigen::MatrixXd ZQZ = sol.Z.transpose() * Q * sol.Z;
    const Eigen::VectorXd y = ZQZ.ldlt().solve(-sol.Z.transpose() * Q * sol.c0);
    c = sol.c0 + sol.Z * y;
  }

  DualSolution s;
  s.phiDual = d.function(c);
  s.spec = spec;
  s.unknowns = d.unknowns;
  s.constraintRank = sol.rank;
  s.freedom = d.unknowns - sol.rank;
  s.criterionValue = c.dot(Q * c);
  s.biorthogonalityError = biorthogonalityError(s.phiDual, phi);
  s.partitionError = partitionOfUnityError(s.phiDual);
  LUXFIELD_CHECK(s.biorthogonalityError < 1e-9);
  return s;
}

BasisPair makeBasisPair(const std::string& name) {
  Basis1D primal = makeBasis(name);
  DualSolution dual = solveDual(primal);
  return BasisPair{std::move(primal), std::move(dual)};
}

BasisPair makeBasisPair(const std::string& name, const DualSpec& spec) {
  Basis1D primal = makeBasis(name);
  DualSolution dual = solveDual(primal, spec);
  return BasisPair{std::move(primal), std::move(dual)};
}

}  // namespace luxfield
