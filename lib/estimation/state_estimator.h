// The LQE of the paper (section II-B): a linear Kalman filter on the human-SLs state x of
// estimation/state_layout.h (48 entries for two arms), fed with the positions z computed upstream
// from motion-capture markers and arm joint angles.
//
// Process model, per coordinate c (position x_c, velocity v_c): constant velocity driven by
// continuous white acceleration noise of spectral density q_g of the coordinate's group g,
// discretised exactly over the prediction step dt:
//   F(dt) = [1 dt; 0 1],   Q(dt) = q_g [dt^3/3  dt^2/2; dt^2/2  dt].
// Measurement model: z_c = x_c + n_c, n_c ~ N(0, r_g), r_g = measurement_std_g^2, for the
// coordinates flagged valid; occluded coordinates drop their rows (never replaced by old values).
// Optional innovation gate (EstimatorConfig::innovation_gate_sigma = k > 0): a row of a known
// coordinate with |z_c - x_c| > k sqrt(p00 + r_g) is rejected like an occluded one; the prior keeps
// growing, so a real jump is accepted again once sqrt(p00) has grown enough (or goes stale).
// F, Q, H and R are block diagonal with one 2x2 block per coordinate, so the 48-state filter is
// exactly 24 independent 2-state filters; this class runs it that way (fixed-size storage for up to
// kMaxArms arms, no allocation after Setup). tests/estimation checks it against a dense Kalman filter.
//
// Initialisation: a coordinate is unknown until its first valid measurement, which sets
// x_c = z_c, v_c = 0, P_c = diag(r_g, initial_velocity_std_g^2) (the limit of an update from an
// infinite prior: gain (1, 0)). Unknown coordinates are not predicted.
//
// Published gain norm (paper: K_F = ||K(t)||_F). At every Update the filter evaluates the gain
// with the full nominal H (every coordinate, occluded or not) from the prior covariance:
//   K = P H' (H P H' + R)^-1,   K_F = ||D K||_F,   D = diag(1 on position rows, tau on velocity rows),
// tau = EstimatorConfig::gain_velocity_time_constant_s. For the rows actually used, these columns
// are exactly the applied gain; an occluded coordinate contributes the (larger) gain it would get,
// so K_F rises with uncertainty instead of falling with the number of visible markers. Unknown
// coordinates count as (1, 0). K_F is held between updates (the 1 kHz steps see the value of the
// last 100 Hz frame); before the first update K_F = sqrt(MeasurementDim). last_gain_norm() is the
// literal ||K_used||_F of the 48 x m gain of the last update (m = rows used, SI, velocity rows 1/s).
#pragma once

#include <Eigen/Core>

#include <array>

#include "estimation/estimator_config.h"
#include "estimation/state_layout.h"

namespace slb::estimation {

/// Predicted mean states over a horizon: column k of x is the state at t + k * stage_dt_s,
/// k = 0..num_stages (column 0 is the current estimate). Rows 0..StateDim(num_arms)-1 are used.
/// x lives on the heap (up to 84 x 129 doubles, 87 kB at 4 arms and 128 stages): Reserve() it once
/// at setup, then PredictHorizon never allocates.
struct Horizon {
  Eigen::MatrixXd x;
  int num_stages{0};
  int num_arms{0};
  double stage_dt_s{0.0};

  /// Sizes x for `num_arms` arms and up to `max_stages` stages (allocates).
  void Reserve(int num_arms_max, int max_stages) { x.setZero(StateDim(num_arms_max), max_stages + 1); }

  auto stage(int k) const { return x.col(k).head(StateDim(num_arms)); }
};

struct UpdateResult {
  int rows_used{0};         ///< valid, finite rows applied (including those that initialised)
  int rows_initialised{0};  ///< rows whose coordinate was unknown and was set from z
  int rows_non_finite{0};   ///< rows flagged valid but NaN / inf: dropped
  int rows_gated{0};        ///< rows rejected by the innovation gate (treated as occluded)
  double k_f{0.0};          ///< published K_F after this update
};

class StateEstimator {
 public:
  StateEstimator() = default;

  /// Validates `config` (slb::Error if invalid), sets the number of arms (0..kMaxArms; slb::Error
  /// otherwise) and clears the filter: every coordinate unknown.
  void Setup(const EstimatorConfig& config, int num_arms);
  /// Forgets every estimate (all coordinates unknown), keeps the configuration.
  void Reset();

  /// Time update over dt_s >= 0 [s]: x <- F x, P <- F P F' + Q per known coordinate. No allocation.
  void Predict(double dt_s);

  /// Measurement update with z (size MeasurementDim) and its validity mask (same size). Rows that
  /// are not valid or not finite are dropped. Computes K_F (see the file comment). No allocation.
  UpdateResult Update(const MeasurementVector& z, const ValidMask& valid);

  /// Constant-velocity extrapolation of the mean, x_k = F(k stage_dt_s) x for k = 0..n
  /// (0 <= n <= kMaxHorizon, stage_dt_s > 0). No allocation when `out` has been reserved for at
  /// least this many arms and stages (otherwise it is resized first).
  void PredictHorizon(int n, double stage_dt_s, Horizon* out) const;

  /// Published K_F (dimensionless, see the file comment).
  double k_f() const { return k_f_; }
  /// ||K||_F of the gain actually applied by the last update (state_dim x rows used) [SI].
  double last_gain_norm() const { return last_gain_norm_; }
  /// ||D K||_F evaluated now, from the current covariance (what K_F would be if a frame arrived now).
  double NominalGainNorm() const;

  bool known(int coordinate) const { return known_[static_cast<std::size_t>(coordinate)]; }
  bool AllKnown() const;
  /// Time since the last valid measurement of coordinate c [s] (infinite while unknown).
  double age_s(int coordinate) const;
  /// True when some coordinate is unknown or has not been measured for longer than max_occlusion.
  bool AnyStale() const;

  int num_arms() const { return num_arms_; }
  int state_dim() const { return StateDim(num_arms_); }
  int measurement_dim() const { return MeasurementDim(num_arms_); }
  const EstimatorConfig& config() const { return config_; }

  /// Mean state (unknown coordinates: position 0 or last held value, velocity 0). No allocation.
  void GetStateVector(StateVector* x) const;
  /// Dense views for tests and diagnostics (they resize their outputs, so they may allocate):
  /// covariance P (unknown coordinates: infinite diagonal), the gain actually applied by the last
  /// update (state_dim x rows used, columns in row order of z), and the nominal full-H gain of the
  /// last update (state_dim x measurement_dim, unscaled).
  void GetCovariance(Eigen::MatrixXd* p) const;
  void GetLastGain(Eigen::MatrixXd* k) const;
  void GetLastNominalGain(Eigen::MatrixXd* k) const;

 private:
  // One coordinate: mean position / velocity and the symmetric 2x2 covariance.
  struct Coordinate {
    double x = 0.0, v = 0.0;
    double p00 = 0.0, p01 = 0.0, p11 = 0.0;
  };

  EstimatorConfig config_{};
  int num_arms_ = -1;
  int m_ = 0;  // measurement dimension = number of coordinates
  double k_f_ = 0.0;
  double last_gain_norm_ = 0.0;
  std::array<Coordinate, kMaxMeasurementDim> c_{};
  std::array<double, kMaxMeasurementDim> q_{};       // spectral density [m^2/s^3]
  std::array<double, kMaxMeasurementDim> r_{};       // measurement variance [m^2]
  std::array<double, kMaxMeasurementDim> p0_vel_{};  // initial velocity variance [m^2/s^2]
  std::array<double, kMaxMeasurementDim> age_s_{};   // since the last valid measurement
  std::array<bool, kMaxMeasurementDim> known_{};
  std::array<double, kMaxMeasurementDim> gain_pos_{};  // nominal gain of the last update
  std::array<double, kMaxMeasurementDim> gain_vel_{};  // [1/s]
  std::array<bool, kMaxMeasurementDim> used_{};        // row used by the last update
};

}  // namespace slb::estimation
