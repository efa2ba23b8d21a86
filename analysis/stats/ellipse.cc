#include "analysis/stats/ellipse.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <numbers>
#include <string>

#include "common/error.h"

namespace slb::analysis {

double ChiSquared2Quantile(double level) {
  if (!(level > 0.0 && level < 1.0)) throw Error("ellipse coverage level must be in (0, 1)");
  return -2.0 * std::log1p(-level);
}

double PredictionFQuantile(int n, double level) {
  if (!(level > 0.0 && level < 1.0)) throw Error("ellipse coverage level must be in (0, 1)");
  if (n < 3) throw Error("prediction ellipse needs at least 3 points, got " + std::to_string(n));
  const double dn = n;
  const double f = boost::math::quantile(boost::math::fisher_f_distribution<double>(2.0, dn - 2.0), level);
  return 2.0 * (dn - 1.0) * (dn + 1.0) / (dn * (dn - 2.0)) * f;
}

namespace {

// The ellipse of n points with mean `mean` and covariance `covariance` (divisor n - 1).
PredictionEllipse FromMoments(int n, const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance, double level,
                              EllipseQuantile quantile, DegenerateScatter degenerate) {
  PredictionEllipse e;
  e.c = quantile == EllipseQuantile::kFisherF ? PredictionFQuantile(n, level) : ChiSquared2Quantile(level);
  e.mean = mean;
  e.covariance = covariance;
  // Eigen-decomposition of the symmetric 2x2 [[sxx, sxy], [sxy, syy]] in closed form:
  // l = (sxx + syy)/2 +- sqrt(((sxx - syy)/2)^2 + sxy^2); major axis at 0.5 atan2(2 sxy, sxx - syy).
  const double sxx = e.covariance(0, 0), syy = e.covariance(1, 1), sxy = e.covariance(0, 1);
  const double mid = 0.5 * (sxx + syy);
  const double rad = std::hypot(0.5 * (sxx - syy), sxy);
  const double l1 = mid + rad;
  double l2 = l1 > 0.0 ? (sxx * syy - sxy * sxy) / l1 : 0.0;  // det / l1: no cancellation in mid - rad
  if (!(l2 > 1e-12 * l1)) {
    if (degenerate == DegenerateScatter::kThrow)
      throw Error("prediction ellipse: the points are collinear or identical (covariance rank < 2)");
    l2 = 0.0;
  }
  e.semi_major = std::sqrt(e.c * l1);
  e.semi_minor = std::sqrt(e.c * l2);
  e.area = std::numbers::pi * e.c * std::sqrt(l1 * l2);
  double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // in [-pi/2, pi/2]
  if (angle <= -std::numbers::pi / 2) angle += std::numbers::pi;
  e.orientation_rad = angle;
  return e;
}

void CheckCount(int n) {
  if (n < 3) throw Error("prediction ellipse needs at least 3 points, got " + std::to_string(n));
}

}  // namespace

void ScatterMoments::Add(const Eigen::Vector2d& p) {
  ++n_;
  if (!p.allFinite()) {
    if (first_non_finite_ == 0) first_non_finite_ = n_;
    return;
  }
  if (first_non_finite_ != 0) return;
  const Eigen::Vector2d d = p - mean_;
  mean_ += d / n_;
  const Eigen::Vector2d after = p - mean_;
  mxx_ += d.x() * after.x();
  myy_ += d.y() * after.y();
  mxy_ += d.x() * after.y();
}

Eigen::Matrix2d ScatterMoments::Covariance() const {
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  if (n_ < 2) return c;
  c << mxx_, mxy_, mxy_, myy_;
  return c / (n_ - 1);
}

PredictionEllipse FitPredictionEllipse(const std::vector<Eigen::Vector2d>& points, double level,
                                       EllipseQuantile quantile, DegenerateScatter degenerate) {
  const int n = static_cast<int>(points.size());
  CheckCount(n);
  if (quantile == EllipseQuantile::kFisherF) PredictionFQuantile(n, level);  // the level's error first
  else ChiSquared2Quantile(level);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    if (!points[i].allFinite()) throw Error("prediction ellipse: point " + std::to_string(i + 1) + " is not finite");
    mean += points[i];
  }
  mean /= n;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= (n - 1);
  return FromMoments(n, mean, covariance, level, quantile, degenerate);
}

PredictionEllipse FitPredictionEllipse(const ScatterMoments& moments, double level, EllipseQuantile quantile,
                                       DegenerateScatter degenerate) {
  CheckCount(moments.n());
  if (quantile == EllipseQuantile::kFisherF) PredictionFQuantile(moments.n(), level);
  else ChiSquared2Quantile(level);
  if (moments.first_non_finite() != 0) {
    throw Error("prediction ellipse: point " + std::to_string(moments.first_non_finite()) + " is not finite");
  }
  return FromMoments(moments.n(), moments.mean(), moments.Covariance(), level, quantile, degenerate);
}

}  // namespace slb::analysis
