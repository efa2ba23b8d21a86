// Tests of analysis/filter/butterworth: FACTS.md section 3 (coefficients, zi, filtfilt vectors in
// both padding conventions), the closed-form order-2 bilinear transform, the Butterworth magnitude
// law for several orders, steady state of lfilter_zi and invariance of constants.
#include "analysis/filter/butterworth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/error.h"

namespace slb::analysis {
namespace {

std::vector<double> FactsSignal() {
  std::vector<double> x(20);
  for (int n = 0; n < 20; ++n)
    x[n] = std::sin(2.0 * std::numbers::pi * n / 100.0) + (n % 3 == 0 ? 0.5 : 0.0) + 0.1 * n;
  return x;
}

TEST(ButterworthTest, FirstOrderMatchesFacts) {
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  ASSERT_EQ(tf.b.size(), 2u);
  ASSERT_EQ(tf.a.size(), 2u);
  EXPECT_NEAR(tf.b[0], 0.05919070381840544, 1e-16);
  EXPECT_NEAR(tf.b[1], 0.05919070381840544, 1e-16);
  EXPECT_DOUBLE_EQ(tf.a[0], 1.0);
  EXPECT_NEAR(tf.a[1], -0.881618592363189, 1e-15);
  const std::vector<double> zi = LFilterZi(tf);
  ASSERT_EQ(zi.size(), 1u);
  EXPECT_NEAR(zi[0], 0.9408092961815933, 1e-15);
}

TEST(ButterworthTest, SecondOrderMatchesBilinearClosedForm) {
  // H(s) = 1/(s^2 + sqrt2 s + 1), s = (1/K)(1 - z^-1)/(1 + z^-1), K = tan(pi fc/fs).
  for (const double fc : {0.5, 2.0, 6.0, 20.0, 45.0}) {
    const double k = std::tan(std::numbers::pi * fc / 100.0);
    const double d = 1.0 + std::sqrt(2.0) * k + k * k;
    const TransferFunction tf = ButterworthLowPass(2, fc, 100.0);
    ASSERT_EQ(tf.b.size(), 3u);
    EXPECT_NEAR(tf.b[0], k * k / d, 1e-14) << fc;
    EXPECT_NEAR(tf.b[1], 2.0 * k * k / d, 1e-14) << fc;
    EXPECT_NEAR(tf.b[2], k * k / d, 1e-14) << fc;
    EXPECT_NEAR(tf.a[0], 1.0, 1e-15);
    EXPECT_NEAR(tf.a[1], 2.0 * (k * k - 1.0) / d, 1e-14) << fc;
    EXPECT_NEAR(tf.a[2], (1.0 - std::sqrt(2.0) * k + k * k) / d, 1e-14) << fc;
  }
}

TEST(ButterworthTest, MagnitudeFollowsButterworthLaw) {
  // |H(e^{iw})|^2 = 1/(1 + (tan(w/2)/K)^(2N)); -3 dB at the cutoff for every order.
  const double fs = 100.0, fc = 8.0;
  const double k = std::tan(std::numbers::pi * fc / fs);
  for (int order = 1; order <= 8; ++order) {
    const TransferFunction tf = ButterworthLowPass(order, fc, fs);
    EXPECT_EQ(tf.order(), order);
    for (const double f : {0.0, 1.0, 4.0, 8.0, 15.0, 30.0, 49.0}) {
      const double w = 2.0 * std::numbers::pi * f / fs;
      const double expected = 1.0 / (1.0 + std::pow(std::tan(w / 2.0) / k, 2 * order));
      EXPECT_NEAR(std::norm(FrequencyResponse(tf, w)), expected, 1e-10) << "order " << order << " f " << f;
    }
  }
}

TEST(ButterworthTest, ZeroPhaseCascadeHalvesMagnitudeAtCutoff) {
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  const auto mag2 = [&](double f) { return std::norm(FrequencyResponse(tf, 2.0 * std::numbers::pi * f / 100.0)); };
  EXPECT_NEAR(mag2(2.0), 0.5, 1e-12);                   // |H|^2 of the forward-backward cascade
  EXPECT_NEAR(mag2(1.288), std::sqrt(0.5), 1e-3);       // -3 dB point of the cascade (FACTS)
}

TEST(ButterworthTest, LFilterZiIsSteadyStateForAnyOrder) {
  // A unit step started from zi stays at 1. In (b, a) form the poles crowd z = 1 as the order
  // grows (sum(a) = prod(1 - z_k) ~ (2K)^N), so rounding is amplified: ~1e-15 at orders 1-2,
  // ~1e-12 at order 6 with K = tan(pi 3/100).
  for (int order = 1; order <= 6; ++order) {
    const TransferFunction tf = ButterworthLowPass(order, 3.0, 100.0);
    const double tol = order <= 2 ? 1e-14 : 1e-10;
    const double dc = FrequencyResponse(tf, 0.0).real();
    EXPECT_NEAR(dc, 1.0, tol) << order;
    std::vector<double> state = LFilterZi(tf);
    const std::vector<double> zi = state;
    const std::vector<double> y = LFilter(tf, std::vector<double>(50, 1.0), &state);
    for (double v : y) EXPECT_NEAR(v, 1.0, tol) << order;
    for (size_t i = 0; i < zi.size(); ++i) EXPECT_NEAR(state[i], zi[i], tol * 10) << order;
  }
}

TEST(ButterworthTest, LFilterMatchesDirectFormDifferenceEquation) {
  const TransferFunction tf = ButterworthLowPass(3, 5.0, 100.0);
  const std::vector<double> x = FactsSignal();
  const std::vector<double> y = LFilter(tf, x);
  // y[n] = sum b_k x[n-k] - sum_{k>=1} a_k y[n-k], zero initial conditions.
  std::vector<double> ref(x.size(), 0.0);
  for (size_t n = 0; n < x.size(); ++n) {
    double acc = 0.0;
    for (size_t k = 0; k < tf.b.size() && k <= n; ++k) acc += tf.b[k] * x[n - k];
    for (size_t k = 1; k < tf.a.size() && k <= n; ++k) acc -= tf.a[k] * ref[n - k];
    ref[n] = acc;
  }
  for (size_t n = 0; n < x.size(); ++n) EXPECT_NEAR(y[n], ref[n], 1e-13) << n;
}

TEST(ButterworthTest, FiltFiltScipyPaddingMatchesFacts) {
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  EXPECT_EQ(FiltFiltPadLength(tf, PadConvention::kScipy), 6);
  const std::vector<double> y = FiltFilt(tf, FactsSignal(), PadConvention::kScipy);
  ASSERT_EQ(y.size(), 20u);
  EXPECT_NEAR(y[0], 0.635401129780491, 1e-12);
  EXPECT_NEAR(y[1], 0.718684593944075, 1e-12);
  EXPECT_NEAR(y[9], 1.526717147820479, 1e-12);
  EXPECT_NEAR(y[19], 2.385753862475463, 1e-12);
}

TEST(ButterworthTest, FiltFiltMatlabPaddingIsDefaultAndMatchesFacts) {
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  EXPECT_EQ(FiltFiltPadLength(tf, PadConvention::kMatlab), 3);
  const std::vector<double> y = FiltFilt(tf, FactsSignal());
  ASSERT_EQ(y.size(), 20u);
  EXPECT_NEAR(y[0], 0.720834997584362, 1e-12);
  EXPECT_NEAR(y[1], 0.789940301292163, 1e-12);
  EXPECT_NEAR(y[9], 1.50938615567389, 1e-12);
  EXPECT_NEAR(y[19], 2.218771111521382, 1e-12);
}

TEST(ButterworthTest, FiltFiltLeavesConstantsUnchanged) {
  for (int order = 1; order <= 4; ++order) {
    const TransferFunction tf = ButterworthLowPass(order, 2.0, 100.0);
    for (const PadConvention pad : {PadConvention::kMatlab, PadConvention::kScipy}) {
      const std::vector<double> c = FiltFilt(tf, std::vector<double>(40, -3.25), pad);
      // FACTS: ~1e-15 at order 1; higher orders only to ~1e-13 .. 1e-11 (see above).
      for (double v : c) EXPECT_NEAR(v, -3.25, order == 1 ? 4e-15 : 1e-10) << order;
    }
  }
}

TEST(ButterworthTest, FiltFiltHasZeroPhaseAndSquaredGainInTheInterior) {
  // Far from the edges filtfilt of a sinusoid is the sinusoid times |H|^2, with no phase shift.
  for (int order = 1; order <= 3; ++order) {
    const TransferFunction tf = ButterworthLowPass(order, 2.0, 100.0);
    for (const double f : {1.0, 2.0, 3.5}) {
      std::vector<double> x(1200);
      for (size_t n = 0; n < x.size(); ++n) x[n] = std::sin(2.0 * std::numbers::pi * f * n / 100.0);
      const std::vector<double> y = FiltFilt(tf, x);
      const double gain = std::norm(FrequencyResponse(tf, 2.0 * std::numbers::pi * f / 100.0));
      for (size_t n = 500; n < 700; ++n) EXPECT_NEAR(y[n], gain * x[n], 1e-9) << order << " " << f << " " << n;
    }
  }
}

TEST(ButterworthTest, RejectsBadInput) {
  EXPECT_THROW(ButterworthLowPass(0, 2.0, 100.0), Error);
  EXPECT_THROW(ButterworthLowPass(kMaxButterworthOrder + 1, 2.0, 100.0), Error);
  EXPECT_THROW(ButterworthLowPass(1, 50.0, 100.0), Error);
  EXPECT_THROW(ButterworthLowPass(1, -1.0, 100.0), Error);
  EXPECT_THROW(ButterworthLowPass(1, 2.0, 0.0), Error);
  EXPECT_THROW(ButterworthLowPass(1, 2.0, std::nan("")), Error);
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  EXPECT_THROW(FiltFilt(tf, std::vector<double>(6, 1.0), PadConvention::kScipy), Error);
  EXPECT_NO_THROW(FiltFilt(tf, std::vector<double>(7, 1.0), PadConvention::kScipy));
  EXPECT_THROW(ParsePadConvention("octave"), Error);
  EXPECT_EQ(ParsePadConvention("scipy"), PadConvention::kScipy);
  try {
    ButterworthLowPass(1, 60.0, 100.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Nyquist"), std::string::npos);
  }
}

}  // namespace
}  // namespace slb::analysis
