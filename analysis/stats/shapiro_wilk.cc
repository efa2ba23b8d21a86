#include "analysis/stats/shapiro_wilk.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <string>

#include "common/error.h"

namespace slb::analysis {

namespace {

// c[0] + c[1] x + ... + c[nord-1] x^(nord-1), evaluated as in swilk.c.
double Poly(const double* cc, int nord, double x) {
  double ret = cc[0];
  if (nord > 1) {
    double p = x * cc[nord - 1];
    for (int j = nord - 2; j > 0; --j) p = (p + cc[j]) * x;
    ret += p;
  }
  return ret;
}

// The half-vector a[1..n/2] of swilk.c (1-based, a[0] unused; a[1] belongs to the extremes).
std::vector<double> HalfCoefficients(int n) {
  static const double c1[6] = {0., .221157, -.147981, -2.07119, 4.434685, -2.706056};
  static const double c2[6] = {0., .042981, -.293762, -1.752461, 5.682633, -3.582633};
  const int nn2 = n / 2;
  std::vector<double> a(nn2 + 1, 0.0);
  const double an = n;
  if (n == 3) {
    a[1] = std::sqrt(0.5);
    return a;
  }
  const boost::math::normal_distribution<double> std_normal;
  const double an25 = an + .25;
  double summ2 = 0.0;
  for (int i = 1; i <= nn2; ++i) {
    a[i] = boost::math::quantile(std_normal, (i - .375) / an25);
    summ2 += a[i] * a[i];
  }
  summ2 *= 2.;
  const double ssumm2 = std::sqrt(summ2);
  const double rsn = 1. / std::sqrt(an);
  const double a1 = Poly(c1, 6, rsn) - a[1] / ssumm2;
  int i1;
  double fac;
  if (n > 5) {
    i1 = 3;
    const double a2 = -a[2] / ssumm2 + Poly(c2, 6, rsn);
    fac = std::sqrt((summ2 - 2. * (a[1] * a[1]) - 2. * (a[2] * a[2])) / (1. - 2. * (a1 * a1) - 2. * (a2 * a2)));
    a[2] = a2;
  } else {
    i1 = 2;
    fac = std::sqrt((summ2 - 2. * (a[1] * a[1])) / (1. - 2. * (a1 * a1)));
  }
  a[1] = a1;
  for (int i = i1; i <= nn2; ++i) a[i] /= -fac;
  return a;
}

double Sign(int v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

void CheckSize(int n) {
  if (n < 3 || n > 5000)
    throw Error("Shapiro-Wilk needs between 3 and 5000 values, got " + std::to_string(n));
}

}  // namespace

std::vector<double> ShapiroWilkCoefficients(int n) {
  CheckSize(n);
  const std::vector<double> a = HalfCoefficients(n);
  std::vector<double> full(n, 0.0);
  for (int i = 0, j = n - 1; i < n; ++i, --j)
    if (i != j) full[i] = Sign(i - j) * a[1 + std::min(i, j)];
  return full;
}

ShapiroWilkResult ShapiroWilk(const std::vector<double>& data) {
  const int n = static_cast<int>(data.size());
  CheckSize(n);
  for (double v : data)
    if (!std::isfinite(v)) throw Error("Shapiro-Wilk: the data contain a non-finite value");
  std::vector<double> x = data;
  std::sort(x.begin(), x.end());
  const double range = x[n - 1] - x[0];
  if (range < 1e-10) throw Error("Shapiro-Wilk: all values are identical (range below 1e-10)");

  const std::vector<double> a = HalfCoefficients(n);
  const double an = n;
  // W as the squared correlation between the data (scaled by the range) and the coefficients.
  double sa = -a[1];
  double sx = x[0] / range;
  for (int i = 1, j = n - 1; i < n; --j) {
    sx += x[i] / range;
    ++i;
    if (i != j) sa += Sign(i - j) * a[std::min(i, j)];
  }
  sa /= n;
  sx /= n;
  double ssa = 0., ssx = 0., sax = 0.;
  for (int i = 0, j = n - 1; i < n; ++i, --j) {
    const double asa = (i != j) ? Sign(i - j) * a[1 + std::min(i, j)] - sa : -sa;
    const double xsx = x[i] / range - sx;
    ssa += asa * asa;
    ssx += xsx * xsx;
    sax += asa * xsx;
  }
  // w1 = 1 - W, computed so as to avoid rounding error for W near 1.
  const double ssassx = std::sqrt(ssa * ssx);
  const double w1 = (ssassx - sax) * (ssassx + sax) / (ssa * ssx);
  ShapiroWilkResult r;
  r.n = n;
  r.w = 1. - w1;

  if (n == 3) {
    const double pi6 = 1.90985931710274;   // 6/pi
    const double stqr = 1.04719755119660;  // asin(sqrt(3/4)) = pi/3
    r.p = std::max(0.0, pi6 * (std::asin(std::sqrt(r.w)) - stqr));
    return r;
  }
  static const double g[2] = {-2.273, .459};
  static const double c3[4] = {.544, -.39978, .025054, -6.714e-4};
  static const double c4[4] = {1.3822, -.77857, .062767, -.0020322};
  static const double c5[4] = {-1.5861, -.31082, -.083751, .0038915};
  static const double c6[3] = {-.4803, -.082676, .0030302};
  double y = std::log(w1);
  const double xx = std::log(an);
  double m, s;
  if (n <= 11) {
    const double gamma = Poly(g, 2, an);
    if (y >= gamma) {
      r.p = 1e-99;  // W so small that the transformation is undefined: p is "obviously" ~0 (R)
      return r;
    }
    y = -std::log(gamma - y);
    m = Poly(c3, 4, an);
    s = std::exp(Poly(c4, 4, an));
  } else {
    m = Poly(c5, 4, xx);
    s = std::exp(Poly(c6, 3, xx));
  }
  r.p = boost::math::cdf(boost::math::complement(boost::math::normal_distribution<double>(m, s), y));
  return r;
}

}  // namespace slb::analysis
