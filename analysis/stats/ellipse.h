// Prediction ellipse of 2-D points (e.g. horizontal force or CoP scatter; Schubert & Kirchner
// 2014, FACTS.md section 5). With the sample mean m, the covariance S (divisor n - 1) and its
// eigenvalues l1 >= l2 (eigenvectors v1, v2), the coverage-level prediction ellipse is
//   (p - m)^T S^-1 (p - m) = c,  c = chi2_{2, level} = -2 ln(1 - level)  (5.991464547107979 at 0.95),
// semi-axes sqrt(c l1), sqrt(c l2), area pi c sqrt(l1 l2), orientation = angle of v1 from the
// x axis in (-pi/2, pi/2] (rad). Units: those of the points (area: squared).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace slb::analysis {

struct PredictionEllipse {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // divisor n - 1
  double chi2 = 0.0;                                     // chi2_{2, level}
  double semi_major = 0.0;
  double semi_minor = 0.0;
  double area = 0.0;
  double orientation_rad = 0.0;  // major axis from +x, in (-pi/2, pi/2]
};

/// chi2 quantile with 2 degrees of freedom: -2 ln(1 - level), 0 < level < 1.
double ChiSquared2Quantile(double level);

/// Throws slb::Error for fewer than 3 points, a non-finite coordinate, level outside (0, 1) or a
/// degenerate (rank < 2, e.g. collinear) scatter.
PredictionEllipse FitPredictionEllipse(const std::vector<Eigen::Vector2d>& points, double level = 0.95);

}  // namespace slb::analysis
