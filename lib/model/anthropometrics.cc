#include "model/anthropometrics.h"

#include <cmath>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::model {

double AnthropometricTable::TotalMassFraction() const {
  double s = 0.0;
  for (const auto& seg : segments) s += seg.count * seg.mass_fraction;
  return s;
}

const SegmentFractions& AnthropometricTable::Segment(const std::string& name) const {
  for (const auto& s : segments) {
    if (s.name == name) return s;
  }
  throw Error("anthropometric table: no segment '" + name + "'");
}

const SegmentFractions& AnthropometricTable::Composite(const std::string& name) const {
  auto it = composite.find(name);
  if (it == composite.end()) throw Error("anthropometric table: no composite segment '" + name + "'");
  return it->second;
}

double AnthropometricTable::LengthFraction(const std::string& name) const {
  auto it = length_fraction.find(name);
  if (it == length_fraction.end()) throw Error("anthropometric table: no length fraction '" + name + "'");
  return it->second;
}

namespace {

constexpr Field kFraction{.bound = OpenClosed(0.0, 1.0)};

template <class Archive>
void VisitFractions(Archive* a, SegmentFractions* s) {
  a->Visit("mass_fraction", &s->mass_fraction, kFraction);
  a->Visit("com_fraction", &s->com_fraction, kFraction);
}

// The fields of data/anthropometrics/*.toml and their layout, declared once
// (common/config_fields.h), with the table's rules: the disjoint segments sum to 1, a composite is
// the sum of its parts, the segments and lengths the model uses are there.
template <class Archive>
void Visit(Archive* a, AnthropometricTable* t) {
  a->Visit("source", &t->source, {.optional = true});
  a->Tables("segment", &t->segments, [](auto* s, SegmentFractions* seg) {
    s->Visit("name", &seg->name);
    VisitFractions(s, seg);
    s->Visit("count", &seg->count, {.bound = Closed(1, 2), .optional = true});
  });
  a->Check("segment", std::abs(t->TotalMassFraction() - 1.0) <= 1e-9,
           "mass fractions (times count) sum to " + std::to_string(t->TotalMassFraction()) + ", expected 1");
  a->Table("composite", [&](auto* c) {
    for (const std::string& name : c->Keys()) {
      c->Table(name, [&](auto* u) {
        SegmentFractions seg;
        seg.name = name;
        VisitFractions(u, &seg);
        std::vector<std::string> parts;
        u->Visit("parts", &parts);
        double sum = 0.0;
        for (const std::string& p : parts) {
          bool found = false;
          for (const auto& s : t->segments) {
            if (s.name != p) continue;
            found = true;
            // A composite holds one of each paired limb only when it is itself a single limb.
            sum += (name == "total_leg" ? 1 : s.count) * s.mass_fraction;
          }
          u->Check("parts", found, "'" + p + "' is not a segment of the table");
        }
        u->Check("mass_fraction", std::abs(sum - seg.mass_fraction) <= 1e-9,
                 "is " + std::to_string(seg.mass_fraction) + " but its parts sum to " + std::to_string(sum));
        t->composite[name] = seg;
      });
    }
    for (const char* needed : {"total_leg", "hat"})
      c->Check(needed, t->composite.count(needed) > 0, "missing field");
  });
  a->Table("length_fraction", [&](auto* l) {
    for (const std::string& name : l->Keys()) l->Visit(name, &t->length_fraction[name], kFraction);
    for (const char* needed : {"shoulder_height", "hip_height", "hip_width"}) {
      l->Check(needed, t->length_fraction.count(needed) > 0, "missing field");
    }
  });
}

}  // namespace

AnthropometricTable LoadAnthropometricTable(const std::filesystem::path& file) {
  const DataFile f = DataFile::Load(file);
  AnthropometricTable t;
  ReadFields(f, [&](FieldReader* a) { Visit(a, &t); });
  return t;
}

HumanSegments ComputeHumanSegments(const AnthropometricTable& table, double height_m, double mass_kg) {
  if (!(height_m >= 0.5 && height_m <= 2.5)) {
    throw Error("height " + std::to_string(height_m) + " m is outside 0.5-2.5 m");
  }
  if (!(mass_kg >= 20.0 && mass_kg <= 300.0)) {
    throw Error("mass " + std::to_string(mass_kg) + " kg is outside 20-300 kg");
  }
  HumanSegments h;
  h.height_m = height_m;
  h.mass_kg = mass_kg;
  h.trunk_length_m = (table.LengthFraction("shoulder_height") - table.LengthFraction("hip_height")) * height_m;
  h.leg_length_m = table.LengthFraction("hip_height") * height_m;
  h.hip_width_m = table.LengthFraction("hip_width") * height_m;
  const SegmentFractions& trunk = table.Segment("trunk");
  h.trunk_mass_kg = trunk.mass_fraction * mass_kg;
  h.trunk_com_fraction = trunk.com_fraction;
  const SegmentFractions& hat = table.Composite("hat");
  h.hat_mass_kg = hat.mass_fraction * mass_kg;
  h.hat_com_fraction = hat.com_fraction;
  const SegmentFractions& leg = table.Composite("total_leg");
  h.leg_mass_kg = leg.mass_fraction * mass_kg;
  h.leg_com_fraction = leg.com_fraction;
  return h;
}

}  // namespace slb::model
