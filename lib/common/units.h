// Units of the quantities in data and configuration files. Everything inside the toolkit is SI
// (m, kg, s, rad, N); files may use other units of the same dimension, declared in the file's
// [units] table, and are converted once at load time.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace slb {

enum class Dimension {
  kDimensionless,
  kLength,               // m
  kMass,                 // kg
  kTime,                 // s
  kAngle,                // rad
  kVelocity,             // m/s
  kAngularVelocity,      // rad/s
  kAngularAcceleration,  // rad/s^2
  kForce,                // N
  kTorque,               // N m
  kFrequency,            // Hz
};

/// The dimension's name as written in [units] tables ("length", "mass", ...).
std::string_view DimensionName(Dimension d);
/// The dimension a [units] key names, or nullopt for a key that is not a dimension.
std::optional<Dimension> DimensionNamed(std::string_view name);
/// Every dimension's name, comma separated, for error messages.
std::string DimensionNames();

/// Factor that converts a value written in `unit` into SI, or nullopt when `unit` is not a known
/// unit of dimension `d` (e.g. "kg" for a length).
std::optional<double> ToSiFactor(Dimension d, std::string_view unit);

/// The units accepted for `d`, comma separated, for error messages.
std::string AcceptedUnits(Dimension d);

}  // namespace slb
