// Prediction ellipse of 2-D points (e.g. horizontal force or CoP scatter; Schubert & Kirchner
// 2014, FACTS.md section 5). With the sample mean m, the covariance S (divisor n - 1) and its
// eigenvalues l1 >= l2 (eigenvectors v1, v2), the coverage-level prediction ellipse is
//   (p - m)^T S^-1 (p - m) = c,
// semi-axes sqrt(c l1), sqrt(c l2), area pi c sqrt(l1 l2), orientation = angle of v1 from the
// x axis in (-pi/2, pi/2] (rad). Units: those of the points (area: squared). Two choices of c:
//  - kChiSquared (default; large-sample): c = chi2_{2, level} = -2 ln(1 - level)
//    (5.991464547107979 at 0.95);
//  - kFisherF (exact for a normal sample of size n; Chew 1966, the form Schubert & Kirchner
//    recommend for posturography, as in M. Duarte's "Prediction ellipse and prediction
//    ellipsoid" notebook): c = 2 (n - 1)(n + 1) / (n (n - 2)) F_{2, n-2}(level), the level
//    quantile of the F distribution with 2 and n - 2 degrees of freedom; c -> chi2 as n grows.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace slb::analysis {

struct PredictionEllipse {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // divisor n - 1
  double c = 0.0;  // squared Mahalanobis radius of the boundary (see the file comment)
  double semi_major = 0.0;
  double semi_minor = 0.0;
  double area = 0.0;
  double orientation_rad = 0.0;  // major axis from +x, in (-pi/2, pi/2]
};

enum class EllipseQuantile { kChiSquared, kFisherF };
/// What a scatter of rank < 2 (collinear or identical points) gives: an error (default), or a
/// degenerate ellipse (semi-minor axis and area 0; orientation of the line, 0 for identical points).
enum class DegenerateScatter { kThrow, kZeroArea };

/// chi2 quantile with 2 degrees of freedom: -2 ln(1 - level), 0 < level < 1.
double ChiSquared2Quantile(double level);
/// 2 (n - 1)(n + 1) / (n (n - 2)) F_{2, n-2}(level) (Boost.Math fisher_f), n >= 3, 0 < level < 1.
double PredictionFQuantile(int n, double level);

/// The running mean and co-moments of a 2-D scatter, one point at a time (Welford 1962, in 2-D):
/// with d = p - m_{n-1}, m_n = m_{n-1} + d / n and M_n = M_{n-1} + d (p - m_n)^T, so that the
/// covariance is M_n / (n - 1) without holding the points (a study's pooled GRF samples stream
/// trial by trial). Agrees with the two-pass mean and covariance to rounding (~1e-15 relative).
class ScatterMoments {
 public:
  void Add(const Eigen::Vector2d& p);
  int n() const { return n_; }
  const Eigen::Vector2d& mean() const { return mean_; }
  /// Divisor n - 1 (zero for fewer than 2 points).
  Eigen::Matrix2d Covariance() const;
  /// The first point (from 1) that was not finite, 0 when every one was.
  int first_non_finite() const { return first_non_finite_; }

 private:
  int n_ = 0;
  int first_non_finite_ = 0;
  Eigen::Vector2d mean_ = Eigen::Vector2d::Zero();
  double mxx_ = 0.0, myy_ = 0.0, mxy_ = 0.0;
};

/// Throws slb::Error for fewer than 3 points, a non-finite coordinate, level outside (0, 1) or
/// (with DegenerateScatter::kThrow) a scatter of rank < 2.
PredictionEllipse FitPredictionEllipse(const std::vector<Eigen::Vector2d>& points, double level = 0.95,
                                       EllipseQuantile quantile = EllipseQuantile::kChiSquared,
                                       DegenerateScatter degenerate = DegenerateScatter::kThrow);
/// The same from streamed moments (the same errors).
PredictionEllipse FitPredictionEllipse(const ScatterMoments& moments, double level = 0.95,
                                       EllipseQuantile quantile = EllipseQuantile::kChiSquared,
                                       DegenerateScatter degenerate = DegenerateScatter::kThrow);

}  // namespace slb::analysis
