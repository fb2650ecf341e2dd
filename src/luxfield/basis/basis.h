// A 1D reconstruction basis {phi_i(x) = phi(x - i)} on a unit grid (one grid step = 1), and
// the description of the space in which its biorthogonal dual is computed (dual.h).
// The 2D and 4D bases are tensor products of this one (docs/METHOD.md, Eq. 2, 3).
#pragma once

#include <string>
#include <vector>

#include "luxfield/basis/piecewise.h"

namespace luxfield {

enum class DualCriterion {
  MinNorm,    // minimise  integral phiDual^2    (default: least noise gain; the paper's Fig. 4)
  Smooth,     // minimise  integral phiDual'^2
  Smoothest,  // minimise  integral phiDual''^2
};

std::string toString(DualCriterion c);
DualCriterion parseDualCriterion(const std::string& name);  // "min-norm", "smooth", "smoothest"

// The space a dual is sought in: piecewise polynomials of `degree` on knots spaced
// 1/knotsPerUnit over [-halfWidth, halfWidth], C^continuity everywhere (also at the support
// ends, where the function meets 0; continuity -1 allows jumps), biorthogonal to every shift of
// the primal, and (when partitionOfUnity) with shifts summing to one.
// The defaults: the dual bellq and hat use (C1 piecewise quadratic on [-2, 2], 4 knots a grid
// step, the minimum-norm solution, partition of unity).
struct DualSpec {
  double halfWidth = 2;
  int degree = 2;
  int continuity = 1;
  int knotsPerUnit = 4;
  DualCriterion criterion = DualCriterion::MinNorm;
  bool partitionOfUnity = true;
};

class Basis1D {
 public:
  Basis1D(std::string name, std::string description, PiecewisePolynomial phi, DualSpec dualSpec)
      : name_(std::move(name)),
        description_(std::move(description)),
        phi_(std::move(phi)),
        dualSpec_(dualSpec) {}

  const std::string& name() const { return name_; }
  const std::string& description() const { return description_; }

  // phi(x) (the function centred on grid point 0); phi_i(x) = eval(x - i).
  double eval(double x) const { return phi_.eval(x); }
  double operator()(double x) const { return phi_.eval(x); }
  std::pair<double, double> support() const { return phi_.support(); }
  double integral() const { return phi_.integral(); }
  double antiderivative(double x) const { return phi_.antiderivative(x); }
  const PiecewisePolynomial& function() const { return phi_; }
  const DualSpec& defaultDualSpec() const { return dualSpec_; }

 private:
  std::string name_, description_;
  PiecewisePolynomial phi_;
  DualSpec dualSpec_;
};

// The registry (basis/registry.cpp): one line per basis.
std::vector<std::string> basisNames();
Basis1D makeBasis(const std::string& name);  // fails with the list of known names

}  // namespace luxfield
