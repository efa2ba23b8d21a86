#include "analysis/io/c3d/c3d_writer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "common/error.h"
#include "common/file_write.h"

namespace slb::analysis::c3d {
namespace {

constexpr int kBlock = 512;
constexpr float kPointScale = -0.1f;  // negative: float storage; |scale| converts residuals (mm)

void PutU16(std::vector<std::uint8_t>* b, std::size_t at, std::uint16_t v) {
  (*b)[at] = static_cast<std::uint8_t>(v & 0xff);
  (*b)[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void PutFloat(std::vector<std::uint8_t>* b, std::size_t at, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int k = 0; k < 4; ++k) (*b)[at + k] = static_cast<std::uint8_t>(u >> (8 * k));
}
void AppendFloat(std::vector<std::uint8_t>* b, float v) {
  b->resize(b->size() + 4);
  PutFloat(b, b->size() - 4, v);
}

// The parameter section under construction: records appended, each offset patched when the next
// record starts.
class ParameterWriter {
 public:
  int Group(const std::string& name, const std::string& description) {
    const int id = ++groups_;
    Begin(name, static_cast<std::int8_t>(-id));
    bytes_.push_back(static_cast<std::uint8_t>(description.size()));
    bytes_.insert(bytes_.end(), description.begin(), description.end());
    return id;
  }
  void Int(int group, const std::string& name, const std::vector<int>& values, bool scalar = false) {
    Ints(group, name, values,
         scalar ? std::vector<int>{} : std::vector<int>{static_cast<int>(values.size())});
  }
  void Ints(int group, const std::string& name, const std::vector<int>& values,
            const std::vector<int>& dims) {
    Param(group, name, 2, dims);
    for (const int v : values) {
      bytes_.push_back(static_cast<std::uint8_t>(v & 0xff));
      bytes_.push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
    }
    End();
  }
  void Float(int group, const std::string& name, const std::vector<double>& values, std::vector<int> dims) {
    Param(group, name, 4, dims);
    for (const double v : values) AppendFloat(&bytes_, static_cast<float>(v));
    End();
  }
  void Text(int group, const std::string& name, const std::string& value) {
    Param(group, name, -1, {static_cast<int>(value.size())});
    bytes_.insert(bytes_.end(), value.begin(), value.end());
    End();
  }
  void Texts(int group, const std::string& name, const std::vector<std::string>& values) {
    std::size_t len = 1;
    for (const auto& v : values) len = std::max(len, v.size());
    if (len > 255)
      throw Error("C3D writer: " + name + ": a text of " + std::to_string(len) + " characters (at most 255)");
    if (values.size() > 255)
      throw Error("C3D writer: " + name + ": " + std::to_string(values.size()) + " entries (at most 255)");
    Param(group, name, -1, {static_cast<int>(len), static_cast<int>(values.size())});
    for (const auto& v : values) {
      bytes_.insert(bytes_.end(), v.begin(), v.end());
      bytes_.insert(bytes_.end(), len - v.size(), ' ');
    }
    End();
  }
  /// The section, padded to whole blocks, with its 4-byte header.
  std::vector<std::uint8_t> Finish() {
    if (last_offset_at_) PutU16(&bytes_, *last_offset_at_, 0);  // the last record ends the section
    const std::size_t blocks = (bytes_.size() + 4 + kBlock - 1) / kBlock;
    if (blocks > 255) throw Error("C3D writer: the parameter section needs more than 255 blocks");
    std::vector<std::uint8_t> out(blocks * kBlock, 0);
    out[0] = 1;
    out[1] = 0x50;
    out[2] = static_cast<std::uint8_t>(blocks);
    out[3] = 84;  // Intel
    std::copy(bytes_.begin(), bytes_.end(), out.begin() + 4);
    return out;
  }

 private:
  void Begin(const std::string& name, std::int8_t id) {
    Close();
    bytes_.push_back(static_cast<std::uint8_t>(name.size()));
    bytes_.push_back(static_cast<std::uint8_t>(id));
    bytes_.insert(bytes_.end(), name.begin(), name.end());
    last_offset_at_ = bytes_.size();
    bytes_.push_back(0);
    bytes_.push_back(0);
  }
  void Param(int group, const std::string& name, int type, const std::vector<int>& dims) {
    Begin(name, static_cast<std::int8_t>(group));
    bytes_.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(type)));
    bytes_.push_back(static_cast<std::uint8_t>(dims.size()));
    for (const int d : dims) {
      if (d < 0 || d > 255)
        throw Error("C3D writer: " + name + ": dimension " + std::to_string(d) + " (at most 255)");
      bytes_.push_back(static_cast<std::uint8_t>(d));
    }
  }
  void End() { bytes_.push_back(0); }  // no description
  // The offset of the open record: from its offset word to the next record.
  void Close() {
    if (last_offset_at_)
      PutU16(&bytes_, *last_offset_at_, static_cast<std::uint16_t>(bytes_.size() - *last_offset_at_));
  }
  std::vector<std::uint8_t> bytes_;
  std::optional<std::size_t> last_offset_at_;
  int groups_{0};
};

}  // namespace

std::vector<std::uint8_t> EncodeC3d(const C3dWriteData& d) {
  const int np = static_cast<int>(d.point_labels.size());
  const int na = static_cast<int>(d.analog_labels.size());
  const int n = d.num_frames;
  if (!(std::isfinite(d.point_rate_hz) && d.point_rate_hz > 0))
    throw Error("C3D writer: the frame rate must be positive");
  if (n < 0 || d.xyz_m.size() != static_cast<std::size_t>(n) * np * 3)
    throw Error("C3D writer: " + std::to_string(d.xyz_m.size()) + " coordinates for " + std::to_string(n) +
                " frames of " + std::to_string(np) + " points");
  if (np > 255 || na > 255) throw Error("C3D writer: at most 255 points and 255 analog channels");
  if (d.analog_per_frame < 1 || d.analog_per_frame * na > 65535)
    throw Error("C3D writer: analog samples per frame must be 1 .. 65535 / channels");
  if (d.analog.size() != static_cast<std::size_t>(n) * d.analog_per_frame * na ||
      d.analog_units.size() != d.analog_labels.size())
    throw Error("C3D writer: analog values, labels and units do not match the frames and channels");

  // The parameter section; its size does not depend on DATA_START's value, so it is built twice.
  const auto parameters = [&](int data_start) {
    ParameterWriter pw;
    const int point = pw.Group("POINT", "3-D point parameters");
    pw.Int(point, "USED", {np}, true);
    pw.Float(point, "SCALE", {kPointScale}, {});
    pw.Float(point, "RATE", {d.point_rate_hz}, {});
    pw.Int(point, "FRAMES", {std::min(n, 65535)}, true);
    pw.Int(point, "DATA_START", {data_start}, true);
    pw.Text(point, "UNITS", "mm");
    pw.Texts(point, "LABELS", d.point_labels);
    pw.Texts(point, "DESCRIPTIONS", std::vector<std::string>(d.point_labels.size(), ""));
    const int analog = pw.Group("ANALOG", "analog data parameters");
    pw.Int(analog, "USED", {na}, true);
    pw.Float(analog, "RATE", {d.point_rate_hz * d.analog_per_frame}, {});
    pw.Float(analog, "GEN_SCALE", {1.0}, {});
    pw.Float(analog, "SCALE", std::vector<double>(na, 1.0), {na});
    pw.Int(analog, "OFFSET", std::vector<int>(na, 0));
    pw.Texts(analog, "LABELS", d.analog_labels);
    pw.Texts(analog, "DESCRIPTIONS", std::vector<std::string>(d.analog_labels.size(), ""));
    pw.Texts(analog, "UNITS", d.analog_units);
    pw.Text(analog, "FORMAT", "SIGNED");
    pw.Int(analog, "BITS", {16}, true);
    const int fp = pw.Group("FORCE_PLATFORM", "force platforms");
    const int nf = static_cast<int>(d.plates.size());
    pw.Int(fp, "USED", {nf}, true);
    pw.Int(fp, "TYPE", std::vector<int>(nf, 2));
    pw.Int(fp, "ZERO", {1, 0});
    std::vector<double> corners, origins;
    std::vector<int> channels;
    for (const auto& p : d.plates) {
      for (const auto& c : p.corners_m)
        for (int k = 0; k < 3; ++k) corners.push_back(c[k] * 1000.0);
      for (int k = 0; k < 3; ++k) origins.push_back(p.origin_m[k] * 1000.0);
      for (const int c : p.channels) {
        if (c < 0 || c >= na) throw Error("C3D writer: a plate channel outside the analog channels");
        channels.push_back(c + 1);
      }
    }
    pw.Float(fp, "CORNERS", corners, {3, 4, nf});
    pw.Float(fp, "ORIGIN", origins, {3, nf});
    pw.Ints(fp, "CHANNEL", channels, {6, nf});
    const int event = pw.Group("EVENT", "events");
    const int ne = static_cast<int>(d.events.size());
    pw.Int(event, "USED", {ne}, true);
    std::vector<std::string> contexts, labels;
    std::vector<double> times;
    for (const Event& e : d.events) {
      if (!std::isfinite(e.time_s)) throw Error("C3D writer: event '" + e.label + "' has no finite time");
      contexts.push_back(e.context);
      labels.push_back(e.label);
      const double minutes = std::floor(e.time_s / 60.0);
      times.push_back(minutes);
      times.push_back(e.time_s - 60.0 * minutes);
    }
    pw.Texts(event, "CONTEXTS", contexts);
    pw.Texts(event, "LABELS", labels);
    pw.Float(event, "TIMES", times, {2, ne});
    const int trial = pw.Group("TRIAL", "trial");
    pw.Int(trial, "ACTUAL_START_FIELD", {1, 0});
    pw.Int(trial, "ACTUAL_END_FIELD", {n & 0xffff, (n >> 16) & 0xffff});
    return pw.Finish();
  };
  const int data_block = 2 + static_cast<int>(parameters(0).size() / kBlock);
  if (data_block > 65535) throw Error("C3D writer: the parameter section is too large");
  std::vector<std::uint8_t> out(kBlock, 0);
  const std::vector<std::uint8_t> params = parameters(data_block);
  out.insert(out.end(), params.begin(), params.end());

  // Header (block 1).
  out[0] = 2;
  out[1] = 0x50;
  PutU16(&out, 2, static_cast<std::uint16_t>(np));
  PutU16(&out, 4, static_cast<std::uint16_t>(na * d.analog_per_frame));
  PutU16(&out, 6, 1);
  PutU16(&out, 8, static_cast<std::uint16_t>(std::min(std::max(n, 1), 65535)));
  PutU16(&out, 10, 10);  // maximum interpolation gap (frames), informative
  PutFloat(&out, 12, kPointScale);
  PutU16(&out, 16, static_cast<std::uint16_t>(data_block));
  PutU16(&out, 18, static_cast<std::uint16_t>(d.analog_per_frame));
  PutFloat(&out, 20, static_cast<float>(d.point_rate_hz));

  // Data.
  out.reserve(out.size() + static_cast<std::size_t>(n) * (np * 4 + na * d.analog_per_frame) * 4 + kBlock);
  for (int f = 0; f < n; ++f) {
    for (int p = 0; p < np; ++p) {
      const double* x = &d.xyz_m[(static_cast<std::size_t>(f) * np + p) * 3];
      const bool valid = std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
      for (int k = 0; k < 3; ++k) AppendFloat(&out, valid ? static_cast<float>(x[k] * 1000.0) : 0.0f);
      AppendFloat(&out, valid ? 0.0f : -1.0f);
    }
    const std::size_t base = static_cast<std::size_t>(f) * d.analog_per_frame * na;
    for (int k = 0; k < d.analog_per_frame * na; ++k)
      AppendFloat(&out, static_cast<float>(d.analog[base + k]));
  }
  out.resize((out.size() + kBlock - 1) / kBlock * kBlock, 0);
  return out;
}

void WriteC3d(const std::string& path, const C3dWriteData& data) {
  const std::vector<std::uint8_t> bytes = EncodeC3d(data);
  WriteFile(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace slb::analysis::c3d
