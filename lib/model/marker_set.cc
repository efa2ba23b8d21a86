#include "model/marker_set.h"

#include <Eigen/Eigenvalues>

#include <array>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::model {

int MarkerSet::Index(const std::string& n) const {
  for (int i = 0; i < size(); ++i) {
    if (markers[i].name == n) return i;
  }
  return -1;
}

namespace {

constexpr std::array<Word<MarkerRole>, 9> kRoles{{{"hip_left", MarkerRole::kHipLeft},
                                                  {"hip_right", MarkerRole::kHipRight},
                                                  {"backpack", MarkerRole::kBackpack},
                                                  {"heel_left", MarkerRole::kHeelLeft},
                                                  {"toe_left", MarkerRole::kToeLeft},
                                                  {"heel_right", MarkerRole::kHeelRight},
                                                  {"toe_right", MarkerRole::kToeRight},
                                                  {"finger", MarkerRole::kFinger},
                                                  {"other", MarkerRole::kOther}}};

// The slot of a role that one marker at most may have, or nullptr (backpack, other).
int* RoleSlot(MarkerSet* s, MarkerRole role) {
  switch (role) {
    case MarkerRole::kHipLeft:
      return &s->hip_left;
    case MarkerRole::kHipRight:
      return &s->hip_right;
    case MarkerRole::kHeelLeft:
      return &s->heel_left;
    case MarkerRole::kToeLeft:
      return &s->toe_left;
    case MarkerRole::kHeelRight:
      return &s->heel_right;
    case MarkerRole::kToeRight:
      return &s->toe_right;
    case MarkerRole::kFinger:
      return &s->finger;
    case MarkerRole::kBackpack:
    case MarkerRole::kOther:
      return nullptr;
  }
  return nullptr;
}

// The fields of data/markersets/*.toml, declared once (common/config_fields.h), with the set's
// rules: unique names, one marker per body landmark, backpack markers with their position.
template <class Archive>
void Visit(Archive* a, MarkerSet* s) {
  a->Visit("name", &s->name);
  std::vector<MarkerSpec> specs;
  a->Tables("marker", &specs, [&](auto* m, MarkerSpec* spec) {
    m->Visit("name", &spec->name);
    m->Visit("role", &spec->role, kRoles);
    // A marker on the backpack sits within a metre of its frame's origin.
    const bool placed = m->Visit("in_backpack", &spec->in_backpack,
                                 {.unit = Dimension::kLength, .bound = Closed(-1.0, 1.0), .optional = true});
    if (!m->ok()) return;
    m->Check("name", s->Index(spec->name) < 0, "duplicate marker name '" + spec->name + "'");
    const int idx = s->size();
    if (int* slot = RoleSlot(s, spec->role)) {
      m->Check("role", *slot < 0,
               "a second marker with role '" + std::string(kRoles[static_cast<int>(spec->role)].first) + "'");
      *slot = idx;
    }
    if (spec->role == MarkerRole::kBackpack) {
      m->Check("in_backpack", placed, "missing field (a backpack marker's position in the backpack frame)");
      s->backpack.push_back(idx);
    }
    s->markers.push_back(*spec);
  });
  a->Check("marker", static_cast<int>(specs.size()) <= kMaxMarkers,
           "more than " + std::to_string(kMaxMarkers) + " markers");
}

}  // namespace

MarkerSet LoadMarkerSet(const std::filesystem::path& file) {
  const DataFile f = DataFile::Load(file);
  const TableView root = f.root();
  MarkerSet s;
  ReadFields(f, [&](FieldReader* a) { Visit(a, &s); });
  if (s.hip_left < 0 || s.hip_right < 0) root.Fail("marker", "needs one hip_left and one hip_right marker");
  if (s.backpack.size() < 3) root.Fail("marker", "needs at least 3 backpack markers");
  // Non-collinear cluster: the spread matrix must have rank >= 2.
  Vec3 mean = Vec3::Zero();
  for (int i : s.backpack) mean += s.markers[i].in_backpack;
  mean /= static_cast<double>(s.backpack.size());
  Mat3 spread = Mat3::Zero();
  for (int i : s.backpack) {
    const Vec3 d = s.markers[i].in_backpack - mean;
    spread += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat3> es(spread);
  if (es.eigenvalues()(1) < 1e-8) root.Fail("marker", "the backpack markers are collinear");
  return s;
}

}  // namespace slb::model
