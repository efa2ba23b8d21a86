#include "analysis/filter/butterworth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/error.h"

namespace slb::analysis {

namespace {
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
}  // namespace

TransferFunction ButterworthLowPass(int order, double cutoff_hz, double fs_hz) {
  if (order < 1 || order > kMaxButterworthOrder)
    throw Error("Butterworth order " + std::to_string(order) + " is out of range (expected 1.." +
                std::to_string(kMaxButterworthOrder) + ")");
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz))
    throw Error("sampling rate " + Num(fs_hz) + " Hz must be a positive number");
  if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz))
    throw Error("cutoff " + Num(cutoff_hz) + " Hz must be a positive number");
  if (cutoff_hz >= 0.5 * fs_hz)
    throw Error("cutoff " + Num(cutoff_hz) + " Hz must be below the Nyquist frequency fs/2 = " +
                Num(0.5 * fs_hz) + " Hz");
  const double k_warp = std::tan(std::numbers::pi * cutoff_hz / fs_hz);
  using C = std::complex<double>;
  // Poles of the digital filter and the gain; the zeros are all at z = -1.
  std::vector<C> poles;
  C denom_gain(1.0, 0.0);
  for (int m = -order + 1; m <= order - 1; m += 2) {
    const double theta = std::numbers::pi * m / (2.0 * order);
    const C p = m == 0 ? C(-1.0, 0.0) : C(-std::cos(theta), -std::sin(theta));  // analog prototype
    const C s = k_warp * p;                                                        // s / (2 fs)
    poles.push_back((1.0 + s) / (1.0 - s));
    denom_gain *= (1.0 - s);
  }
  const double gain = std::pow(k_warp, order) / denom_gain.real();
  // a = prod (1 - z_k z^-1): expand the polynomial with complex coefficients, keep real parts.
  std::vector<C> a(1, C(1.0, 0.0));
  for (const C& z : poles) {
    std::vector<C> next(a.size() + 1, C(0.0, 0.0));
    for (size_t i = 0; i < a.size(); ++i) {
      next[i] += a[i];
      next[i + 1] -= z * a[i];
    }
    a = std::move(next);
  }
  TransferFunction tf;
  tf.a.resize(a.size());
  for (size_t i = 0; i < a.size(); ++i) tf.a[i] = a[i].real();
  // b = gain * (1 + z^-1)^N: binomial coefficients.
  tf.b.assign(order + 1, 0.0);
  double binom = 1.0;
  for (int i = 0; i <= order; ++i) {
    tf.b[i] = gain * binom;
    binom = binom * (order - i) / (i + 1);
  }
  return tf;
}

std::complex<double> FrequencyResponse(const TransferFunction& tf, double w) {
  using C = std::complex<double>;
  C num(0.0, 0.0), den(0.0, 0.0);
  for (size_t k = 0; k < tf.b.size(); ++k) num += tf.b[k] * std::polar(1.0, -w * static_cast<double>(k));
  for (size_t k = 0; k < tf.a.size(); ++k) den += tf.a[k] * std::polar(1.0, -w * static_cast<double>(k));
  return num / den;
}

namespace {
// Coefficients padded to a common length order()+1 and normalised by a[0].
void Normalised(const TransferFunction& tf, std::vector<double>* b, std::vector<double>* a) {
  SLB_DEMAND(!tf.a.empty() && !tf.b.empty() && tf.a[0] != 0.0, "transfer function needs a[0] != 0");
  const size_t n = std::max(tf.a.size(), tf.b.size());
  b->assign(n, 0.0);
  a->assign(n, 0.0);
  for (size_t i = 0; i < tf.b.size(); ++i) (*b)[i] = tf.b[i] / tf.a[0];
  for (size_t i = 0; i < tf.a.size(); ++i) (*a)[i] = tf.a[i] / tf.a[0];
}
}  // namespace

std::vector<double> LFilterZi(const TransferFunction& tf) {
  std::vector<double> b, a;
  Normalised(tf, &b, &a);
  const int n = static_cast<int>(a.size()) - 1;
  if (n == 0) return {};
  // Unit step at steady state: y = g = sum(b)/sum(a) every sample, and the transposed direct form
  // z_i = z_{i+1} + b_{i+1} x - a_{i+1} y keeps its state, so z_i = sum_{k>i} (b_k - a_k g).
  // This is the solution of scipy's (I - A^T) zi = b[1:] - a[1:] b[0] without a linear solve.
  double sum_a = 0.0, sum_b = 0.0;
  for (int k = 0; k <= n; ++k) {
    sum_a += a[k];
    sum_b += b[k];
  }
  SLB_DEMAND(sum_a != 0.0, "lfilter_zi: the filter has a pole at z = 1 (no steady state)");
  const double g = sum_b / sum_a;
  std::vector<double> zi(n);
  double acc = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    acc += b[i + 1] - a[i + 1] * g;
    zi[i] = acc;
  }
  return zi;
}

std::vector<double> LFilter(const TransferFunction& tf, const std::vector<double>& x, std::vector<double>* state) {
  std::vector<double> b, a;
  Normalised(tf, &b, &a);
  const size_t n = a.size() - 1;
  std::vector<double> z(n, 0.0);
  if (state != nullptr) {
    SLB_DEMAND(state->size() == n, "lfilter state length must equal the filter order");
    z = *state;
  }
  std::vector<double> y(x.size());
  for (size_t t = 0; t < x.size(); ++t) {
    const double xt = x[t];
    const double yt = (n > 0 ? z[0] : 0.0) + b[0] * xt;
    for (size_t i = 0; i + 1 < n; ++i) z[i] = z[i + 1] + b[i + 1] * xt - a[i + 1] * yt;
    if (n > 0) z[n - 1] = b[n] * xt - a[n] * yt;
    y[t] = yt;
  }
  if (state != nullptr) *state = z;
  return y;
}

PadConvention ParsePadConvention(const std::string& word) {
  if (word == "matlab") return PadConvention::kMatlab;
  if (word == "scipy") return PadConvention::kScipy;
  throw Error("unknown padding convention '" + word + "' (expected matlab or scipy)");
}

const char* PadConventionName(PadConvention pad) { return pad == PadConvention::kMatlab ? "matlab" : "scipy"; }

int FiltFiltPadLength(const TransferFunction& tf, PadConvention pad) {
  return pad == PadConvention::kMatlab ? 3 * tf.order() : 3 * (tf.order() + 1);
}

std::vector<double> FiltFilt(const TransferFunction& tf, const std::vector<double>& x, PadConvention pad) {
  const int padlen = FiltFiltPadLength(tf, pad);
  const int n = static_cast<int>(x.size());
  if (n <= padlen)
    throw Error("signal has " + std::to_string(n) + " samples; zero-phase filtering of order " +
                std::to_string(tf.order()) + " with " + PadConventionName(pad) + " padding (" +
                std::to_string(padlen) + " samples) needs at least " + std::to_string(padlen + 1));
  // Odd extension: 2*x[0] - x[padlen..1], x, 2*x[n-1] - x[n-2..n-1-padlen].
  std::vector<double> ext;
  ext.reserve(n + 2 * padlen);
  for (int i = padlen; i >= 1; --i) ext.push_back(2.0 * x[0] - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (int i = n - 2; i >= n - 1 - padlen; --i) ext.push_back(2.0 * x[n - 1] - x[i]);
  const std::vector<double> zi = LFilterZi(tf);
  std::vector<double> state(zi.size());
  for (size_t i = 0; i < zi.size(); ++i) state[i] = zi[i] * ext.front();
  std::vector<double> y = LFilter(tf, ext, &state);
  std::reverse(y.begin(), y.end());
  for (size_t i = 0; i < zi.size(); ++i) state[i] = zi[i] * y.front();
  y = LFilter(tf, y, &state);
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + padlen, y.end() - padlen);
}

}  // namespace slb::analysis
