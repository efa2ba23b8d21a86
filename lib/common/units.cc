#include "common/units.h"

#include <array>
#include <numbers>

namespace slb {
namespace {

struct UnitEntry {
  Dimension dimension;
  std::string_view name;
  double to_si;
};

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr std::array kDimensions = {
    Dimension::kDimensionless,
    Dimension::kLength,
    Dimension::kMass,
    Dimension::kTime,
    Dimension::kAngle,
    Dimension::kVelocity,
    Dimension::kAngularVelocity,
    Dimension::kAngularAcceleration,
    Dimension::kForce,
    Dimension::kTorque,
    Dimension::kFrequency,
};

constexpr std::array kUnits = {
    UnitEntry{Dimension::kDimensionless, "1", 1.0},
    UnitEntry{Dimension::kLength, "m", 1.0},
    UnitEntry{Dimension::kLength, "cm", 1e-2},
    UnitEntry{Dimension::kLength, "mm", 1e-3},
    UnitEntry{Dimension::kMass, "kg", 1.0},
    UnitEntry{Dimension::kMass, "g", 1e-3},
    UnitEntry{Dimension::kTime, "s", 1.0},
    UnitEntry{Dimension::kTime, "ms", 1e-3},
    UnitEntry{Dimension::kTime, "us", 1e-6},
    UnitEntry{Dimension::kAngle, "rad", 1.0},
    UnitEntry{Dimension::kAngle, "deg", kDeg},
    UnitEntry{Dimension::kVelocity, "m/s", 1.0},
    UnitEntry{Dimension::kVelocity, "mm/s", 1e-3},
    UnitEntry{Dimension::kAngularVelocity, "rad/s", 1.0},
    UnitEntry{Dimension::kAngularVelocity, "deg/s", kDeg},
    UnitEntry{Dimension::kAngularAcceleration, "rad/s^2", 1.0},
    UnitEntry{Dimension::kAngularAcceleration, "deg/s^2", kDeg},
    UnitEntry{Dimension::kForce, "N", 1.0},
    UnitEntry{Dimension::kTorque, "N m", 1.0},
    UnitEntry{Dimension::kTorque, "Nm", 1.0},
    UnitEntry{Dimension::kFrequency, "Hz", 1.0},
};

}  // namespace

std::string_view DimensionName(Dimension d) {
  switch (d) {
    case Dimension::kDimensionless: return "dimensionless";
    case Dimension::kLength: return "length";
    case Dimension::kMass: return "mass";
    case Dimension::kTime: return "time";
    case Dimension::kAngle: return "angle";
    case Dimension::kVelocity: return "velocity";
    case Dimension::kAngularVelocity: return "angular_velocity";
    case Dimension::kAngularAcceleration: return "angular_acceleration";
    case Dimension::kForce: return "force";
    case Dimension::kTorque: return "torque";
    case Dimension::kFrequency: return "frequency";
  }
  return "unknown";
}

std::optional<Dimension> DimensionNamed(std::string_view name) {
  for (const Dimension d : kDimensions) {
    if (DimensionName(d) == name) return d;
  }
  return std::nullopt;
}

std::string DimensionNames() {
  std::string out;
  for (const Dimension d : kDimensions) {
    if (!out.empty()) out += ", ";
    out += DimensionName(d);
  }
  return out;
}

std::optional<double> ToSiFactor(Dimension d, std::string_view unit) {
  for (const auto& e : kUnits) {
    if (e.dimension == d && e.name == unit) return e.to_si;
  }
  return std::nullopt;
}

std::string AcceptedUnits(Dimension d) {
  std::string out;
  for (const auto& e : kUnits) {
    if (e.dimension != d) continue;
    if (!out.empty()) out += ", ";
    out += '"';
    out += e.name;
    out += '"';
  }
  return out;
}

}  // namespace slb
