// Tests of analysis/stats/ellipse: FACTS.md section 5 reference points, the chi-square quantile
// against Boost.Math, the eigen-equation of the axes and rotation invariance.
#include "analysis/stats/ellipse.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace slb::analysis {
namespace {

std::vector<Eigen::Vector2d> FactsPoints() {
  const double xy[12][2] = {{30, 2},   {21, 19},   {1, 25}, {-18, 17}, {-26, -1}, {-19, -16},
                            {0, -22},  {22, -15},  {5, 3},  {-4, 6},   {8, -7},   {-6, -5}};
  std::vector<Eigen::Vector2d> p;
  for (const auto& v : xy) p.emplace_back(v[0], v[1]);
  return p;
}

TEST(EllipseTest, ChiSquareQuantile) {
  EXPECT_NEAR(ChiSquared2Quantile(0.95), 5.991464547107979, 1e-14);
  for (const double level : {0.5, 0.9, 0.99})
    EXPECT_NEAR(ChiSquared2Quantile(level),
                boost::math::quantile(boost::math::chi_squared_distribution<double>(2.0), level), 1e-12);
  EXPECT_THROW(ChiSquared2Quantile(1.0), Error);
}

TEST(EllipseTest, FactsReference) {
  const PredictionEllipse e = FitPredictionEllipse(FactsPoints());
  EXPECT_NEAR(e.mean.x(), 1.16667, 5e-6);
  EXPECT_NEAR(e.mean.y(), 0.5, 1e-12);
  EXPECT_NEAR(e.covariance(0, 0), 301.0606, 5e-5);
  EXPECT_NEAR(e.covariance(0, 1), 12.3636, 5e-5);
  EXPECT_NEAR(e.covariance(1, 0), 12.3636, 5e-5);
  EXPECT_NEAR(e.covariance(1, 1), 214.6364, 5e-5);
  EXPECT_NEAR(e.area, 4779.1119, 5e-5);
  EXPECT_NEAR(e.semi_major, 42.5932, 5e-5);
  EXPECT_NEAR(e.semi_minor, 35.7155, 5e-5);
}

// Streamed moments (one point at a time, Welford) against the FACTS.md reference values and the
// two-pass fit; offsetting the points by 1e4 keeps the covariance (the one-pass sum of squares
// would lose ~8 digits there).
TEST(EllipseTest, StreamedMomentsMatchTheTwoPassFit) {
  for (const double offset : {0.0, 1e4}) {
    ScatterMoments m;
    std::vector<Eigen::Vector2d> pts;
    for (const Eigen::Vector2d& p : FactsPoints()) {
      pts.push_back(p + Eigen::Vector2d(offset, -offset));
      m.Add(pts.back());
    }
    const PredictionEllipse streamed = FitPredictionEllipse(m);
    const PredictionEllipse two_pass = FitPredictionEllipse(pts);
    EXPECT_NEAR(streamed.covariance(0, 0), 301.0606, 5e-5);
    EXPECT_NEAR(streamed.covariance(0, 1), 12.3636, 5e-5);
    EXPECT_NEAR(streamed.covariance(1, 1), 214.6364, 5e-5);
    EXPECT_NEAR(streamed.area, 4779.1119, 5e-5);
    EXPECT_NEAR(streamed.mean.x(), two_pass.mean.x(), 1e-12 * (1 + offset));
    EXPECT_NEAR(streamed.semi_major, two_pass.semi_major, 1e-9);
    EXPECT_NEAR(streamed.semi_minor, two_pass.semi_minor, 1e-9);
    EXPECT_NEAR(streamed.orientation_rad, two_pass.orientation_rad, 1e-12);
  }
  ScatterMoments bad;
  bad.Add({0, 0});
  bad.Add({1, std::nan("")});
  bad.Add({2, 1});
  bad.Add({3, 0});
  try {
    FitPredictionEllipse(bad);
    ADD_FAILURE() << "a non-finite point must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point 2 is not finite"), std::string::npos) << e.what();
  }
  ScatterMoments two;
  two.Add({0, 0});
  two.Add({1, 1});
  EXPECT_THROW(FitPredictionEllipse(two), Error);
}

TEST(EllipseTest, AxesAreEigenvectors) {
  const PredictionEllipse e = FitPredictionEllipse(FactsPoints());
  const Eigen::Vector2d v1(std::cos(e.orientation_rad), std::sin(e.orientation_rad));
  const Eigen::Vector2d v2(-v1.y(), v1.x());
  const double l1 = e.semi_major * e.semi_major / e.c, l2 = e.semi_minor * e.semi_minor / e.c;
  EXPECT_NEAR((e.covariance * v1 - l1 * v1).norm(), 0.0, 1e-10);
  EXPECT_NEAR((e.covariance * v2 - l2 * v2).norm(), 0.0, 1e-10);
  EXPECT_NEAR(l1 + l2, e.covariance.trace(), 1e-10);
  const Eigen::Matrix2d& s = e.covariance;
  EXPECT_NEAR(l1 * l2, s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0), 1e-8);
}

TEST(EllipseTest, RotatingThePointsRotatesTheEllipse) {
  const double angle = 1.1;
  const Eigen::Matrix2d rot = (Eigen::Matrix2d() << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)).finished();
  std::vector<Eigen::Vector2d> pts = FactsPoints();
  const PredictionEllipse a = FitPredictionEllipse(pts);
  for (auto& p : pts) p = rot * p + Eigen::Vector2d(3.0, -4.0);
  const PredictionEllipse b = FitPredictionEllipse(pts);
  EXPECT_NEAR(b.area, a.area, 1e-8);
  EXPECT_NEAR(b.semi_major, a.semi_major, 1e-10);
  EXPECT_NEAR(b.semi_minor, a.semi_minor, 1e-10);
  double diff = b.orientation_rad - a.orientation_rad - angle;
  diff = std::remainder(diff, std::numbers::pi);  // axes are lines: modulo pi
  EXPECT_NEAR(diff, 0.0, 1e-10);
  EXPECT_GT(b.orientation_rad, -std::numbers::pi / 2);
  EXPECT_LE(b.orientation_rad, std::numbers::pi / 2);
}

TEST(EllipseTest, RejectsBadInput) {
  EXPECT_THROW(FitPredictionEllipse({{0, 0}, {1, 1}}), Error);
  EXPECT_THROW(FitPredictionEllipse({{0, 0}, {1, 1}, {2, 2}, {3, 3}}), Error);  // collinear
  EXPECT_THROW(FitPredictionEllipse({{0, 0}, {1, 0}, {0, std::nan("")}}), Error);
  EXPECT_THROW(FitPredictionEllipse(FactsPoints(), 0.0), Error);
}

// scipy.stats.f.ppf(0.95, 2, 10) = 4.1028210151304005, f.ppf(0.95, 2, 201) = 3.040828049372274
// (SciPy 1.10.1); c = 2 (n-1)(n+1)/(n (n-2)) F tends to chi2_{2,0.95} as n grows.
TEST(EllipseTest, FisherFQuantile) {
  EXPECT_NEAR(PredictionFQuantile(12, 0.95), 2.0 * 11 * 13 / (12.0 * 10) * 4.1028210151304005, 1e-12);
  EXPECT_NEAR(PredictionFQuantile(203, 0.95), 2.0 * 202 * 204 / (203.0 * 201) * 3.040828049372274, 1e-12);
  EXPECT_NEAR(PredictionFQuantile(1000000, 0.95), ChiSquared2Quantile(0.95), 1e-4);
  const PredictionEllipse chi = FitPredictionEllipse(FactsPoints());
  const PredictionEllipse f = FitPredictionEllipse(FactsPoints(), 0.95, EllipseQuantile::kFisherF);
  EXPECT_NEAR(f.area / chi.area, PredictionFQuantile(12, 0.95) / ChiSquared2Quantile(0.95), 1e-12);
  EXPECT_THROW(PredictionFQuantile(2, 0.95), Error);
}

TEST(EllipseTest, DegenerateScatterCanHaveZeroArea) {
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  const PredictionEllipse e =
      FitPredictionEllipse(line, 0.95, EllipseQuantile::kChiSquared, DegenerateScatter::kZeroArea);
  EXPECT_EQ(e.area, 0.0);
  EXPECT_EQ(e.semi_minor, 0.0);
  EXPECT_NEAR(e.orientation_rad, std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(e.semi_major, std::sqrt(e.c * 2.0 * 5.0 / 3.0), 1e-12);  // l1 = var(x) + var(y) = 2 * 5/3
  const std::vector<Eigen::Vector2d> same(5, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(FitPredictionEllipse(same, 0.95, EllipseQuantile::kFisherF, DegenerateScatter::kZeroArea).area,
            0.0);
}

}  // namespace
}  // namespace slb::analysis
