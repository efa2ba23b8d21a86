#include "analysis/io/c3d/c3d_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <unordered_map>

#include "common/error.h"

namespace slb::analysis::c3d {

const char* StorageName(Storage s) { return s == Storage::kFloat ? "float" : "int"; }

bool LengthUnitToMetres(const std::string& unit, double* metres) {
  std::string u;
  for (char c : unit) u.push_back(static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c));
  if (u == "mm" || u == "millimeters" || u == "millimetres")
    *metres = 0.001;
  else if (u == "cm")
    *metres = 0.01;
  else if (u == "m" || u == "mete" || u == "meter" || u == "meters" || u == "metre" || u == "metres")
    *metres = 1.0;
  else if (u == "in" || u == "inch" || u == "inches")
    *metres = 0.0254;
  else
    return false;
  return true;
}

namespace {

constexpr std::size_t kBlock = 512;
// A frame rate above this is not a motion-capture rate (the fastest systems run at tens of kHz).
constexpr double kMaxRateHz = 1e6;

std::string Num(double v) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}

bool UsableRate(double r) { return std::isfinite(r) && r > 0 && r <= kMaxRateHz; }

class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& bytes, const std::string& source)
      : bytes_(bytes), d_(bytes.data()) {
    f_.source = source;
  }

  C3dFile Run() {
    ReadHeaderAndParameters();
    ResolveCounts();
    ResolveFrames();
    ResolveScales();
    ReadData();
    ReadLabels();
    ReadEvents();
    return std::move(f_);
  }

 private:
  [[noreturn]] void Fail(const std::string& block, const std::string& what) const {
    throw Error(f_.source + ": " + block + ": " + what);
  }
  void Warn(const std::string& what) { f_.warnings.push_back(what); }

  std::uint16_t U16(std::size_t off) const { return DecodeU16(f_.processor, d_ + off); }
  double F32(std::size_t off) const { return DecodeFloat(f_.processor, d_ + off); }
  const Parameter* Param(const char* group, const char* name) const {
    return f_.parameters.Find(group, name);
  }
  // First numeric value of GROUP:NAME, if the parameter exists and has one.
  std::optional<double> First(const char* group, const char* name) const {
    const Parameter* p = Param(group, name);
    if (p == nullptr || p->type == -1 || p->values.empty()) return std::nullopt;
    return p->values[0];
  }
  std::optional<double> FirstUnsigned(const char* group, const char* name) const {
    const Parameter* p = Param(group, name);
    if (p == nullptr || p->type == -1 || p->values.empty()) return std::nullopt;
    return p->type == 4 ? p->values[0] : p->Unsigned(0);
  }
  // A count parameter as an int, or -1 when it is not a number from 0 to 2^31 - 1.
  static long long AsCount(double v) { return v >= 0 && v <= 2147483647.0 ? static_cast<long long>(v) : -1; }

  void ReadHeaderAndParameters() {
    const std::size_t size = bytes_.size();
    if (size < kBlock) {
      Fail("header", "the file has " + std::to_string(size) + " bytes, less than the 512-byte header block");
    }
    const int param_block = d_[0];
    if (d_[1] != 0x50) {
      char b[16];
      std::snprintf(b, sizeof(b), "0x%02X", d_[1]);
      Fail("header", std::string("byte 2 is ") + b + ", expected 0x50 (not a C3D file)");
    }
    if (param_block < 2) {
      Fail("header", "byte 1 (the parameter section's block) is " + std::to_string(param_block) +
                         "; the header is block 1, so the parameters start at block 2 or later");
    }
    param_begin_ = (static_cast<std::size_t>(param_block) - 1) * kBlock;
    if (param_begin_ + 4 > size) {
      Fail("header", "the parameter section starts at block " + std::to_string(param_block) +
                         ", beyond the end of the file (" + std::to_string(size) + " bytes, " +
                         std::to_string((size + kBlock - 1) / kBlock) + " blocks)");
    }
    const int processor_byte = d_[param_begin_ + 3];
    if (!ProcessorFromByte(processor_byte, &f_.processor)) {
      Fail("parameter section", "processor type byte is " + std::to_string(processor_byte) +
                                    ", expected 84 (Intel), 85 (DEC) or 86 (MIPS/SGI)");
    }
    const int param_blocks = d_[param_begin_ + 2];
    if (param_blocks == 0)
      Warn("parameter section: its header gives 0 blocks; the records are read to their end");

    header_points_ = U16(2);
    header_analog_total_ = U16(4);
    header_first_ = U16(6);
    header_last_ = U16(8);
    header_scale_ = F32(12);
    header_data_block_ = U16(16);
    header_analog_per_frame_ = U16(18);
    header_rate_ = F32(20);

    data_begin_ = header_data_block_ >= 1 ? (static_cast<std::size_t>(header_data_block_) - 1) * kBlock : 0;
    const std::size_t limit = data_begin_ > param_begin_ ? std::min(size, data_begin_) : size;
    const std::size_t nominal_end =
        param_begin_ + static_cast<std::size_t>(std::max(param_blocks, 1)) * kBlock;
    ParameterSection section =
        ParseParameterSection(d_, param_begin_ + 4, nominal_end, limit, f_.processor, &f_.warnings);
    f_.parameters = std::move(section.parameters);
    param_end_ = section.end_offset;
    // A data section that starts inside the parameter section's blocks while the records run into
    // it is a corrupted file (c3d.org sample18; BTK: "Bad data first block").
    if (!section.ended_normally && data_begin_ > param_begin_ && data_begin_ < nominal_end) {
      Fail("header", "word 9 puts the data section at block " + std::to_string(header_data_block_) +
                         ", inside the parameter section (blocks " + std::to_string(param_block) + " to " +
                         std::to_string(param_block + std::max(param_blocks, 1) - 1) +
                         " by its header), and the parameter records run into it");
    }
  }

  void ResolveCounts() {
    f_.num_points = header_points_;
    if (auto used = FirstUnsigned("POINT", "USED"); used && AsCount(*used) != f_.num_points) {
      Warn("POINT:USED is " + Num(*used) + " but header word 2 gives " + std::to_string(f_.num_points) +
           " points per frame; the header is used (it defines the data layout)");
    }
    int per_frame = header_analog_per_frame_;
    if (per_frame == 0 && header_analog_total_ > 0) {
      Warn("header word 10 (analog samples per frame) is 0 with " + std::to_string(header_analog_total_) +
           " analog values per frame; 1 sample per frame is assumed");
      per_frame = 1;
    }
    const std::optional<double> analog_used = FirstUnsigned("ANALOG", "USED");
    if (per_frame > 1 && header_analog_total_ % per_frame != 0 && analog_used &&
        AsCount(*analog_used) == header_analog_total_ && header_analog_total_ <= 4096) {
      // Some writers (c3d.org sample24, The MotionMonitor) put the channel count in word 3.
      Warn("header word 3 (" + std::to_string(header_analog_total_) + ") is not a multiple of word 10 (" +
           std::to_string(per_frame) +
           " samples per frame) but equals ANALOG:USED; it is read as the number of "
           "channels");
      header_analog_total_ *= per_frame;
    }
    if (per_frame > 0 && header_analog_total_ % per_frame != 0) {
      Fail("header", "word 3 (" + std::to_string(header_analog_total_) +
                         " analog values per frame) is not a multiple of word 10 (" +
                         std::to_string(per_frame) + " samples per channel and frame)");
    }
    f_.analog_per_frame = header_analog_total_ == 0 ? 0 : per_frame;
    f_.num_analog = per_frame > 0 ? header_analog_total_ / per_frame : 0;
    if (f_.num_analog == 0) f_.analog_per_frame = 0;
    if (analog_used && AsCount(*analog_used) != f_.num_analog) {
      Warn("ANALOG:USED is " + Num(*analog_used) + " but the header gives " + std::to_string(f_.num_analog) +
           " analog channels; the header is used (it defines the data layout)");
    }

    // Storage and point scale (the header's sign decides the layout, as BTK and ezc3d do).
    if (!std::isfinite(header_scale_)) {
      Fail("header",
           "words 7-8 (the point scale factor) are " + Num(header_scale_) + ", not a finite number");
    }
    f_.point_scale = header_scale_;
    f_.storage = header_scale_ < 0 ? Storage::kFloat : Storage::kInt;
    if (auto s = First("POINT", "SCALE")) {
      if (!std::isfinite(*s)) {
        Warn("POINT:SCALE is " + Num(*s) + "; the header's scale " + Num(header_scale_) + " is used");
      } else if (std::fabs(*s - header_scale_) > 1e-6 * std::max(1.0, std::fabs(header_scale_))) {
        Warn("POINT:SCALE (" + Num(*s) + ") differs from the header's point scale (" + Num(header_scale_) +
             "); the header's is used");
      }
    }
    if (f_.storage == Storage::kInt && header_scale_ == 0.0 && f_.num_points > 0) {
      Fail("header", "the point scale factor is 0: integer point data cannot be scaled (POINT:SCALE)");
    }

    // Rates: POINT:RATE, else the header's, else ANALOG:RATE / samples per frame.
    const std::optional<double> point_rate = First("POINT", "RATE");
    const std::optional<double> analog_rate = First("ANALOG", "RATE");
    std::string tried;
    if (point_rate && UsableRate(*point_rate)) {
      f_.point_rate_hz = *point_rate;
      if (UsableRate(header_rate_) && std::fabs(header_rate_ - *point_rate) > 1e-4 * *point_rate) {
        Warn("POINT:RATE (" + Num(*point_rate) + " Hz) differs from the header's frame rate (" +
             Num(header_rate_) + " Hz); POINT:RATE is used");
      }
    } else {
      if (point_rate) {
        tried = "POINT:RATE is " + Num(*point_rate);
        Warn("POINT:RATE is " + Num(*point_rate) + " Hz, not a frame rate (positive, finite, at most 1 MHz)");
      }
      if (UsableRate(header_rate_)) {
        f_.point_rate_hz = header_rate_;
      } else if (analog_rate && UsableRate(*analog_rate) && f_.analog_per_frame > 0) {
        f_.point_rate_hz = *analog_rate / f_.analog_per_frame;
      } else {
        tried +=
            std::string(tried.empty() ? "" : ", ") + "header words 11-12 give " + Num(header_rate_) + " Hz";
        if (analog_rate) tried += ", ANALOG:RATE is " + Num(*analog_rate);
        no_rate_reason_ = tried;
      }
    }
    f_.analog_rate_hz = f_.point_rate_hz * f_.analog_per_frame;
    if (f_.num_analog > 0 && analog_rate && UsableRate(*analog_rate) && f_.analog_rate_hz > 0 &&
        std::fabs(*analog_rate - f_.analog_rate_hz) > 1e-3 * f_.analog_rate_hz) {
      Warn("ANALOG:RATE (" + Num(*analog_rate) + " Hz) is not the frame rate x samples per frame (" +
           Num(f_.analog_rate_hz) + " Hz); the latter is used (it defines the data layout)");
    }
  }

  void ResolveFrames() {
    const long long first = header_first_, last = header_last_;
    const bool saturated = last == 65535 || last < first;
    const long long header_n = last >= first ? last - first + 1 : 0;
    long long claimed = header_n;
    long long first_frame = first >= 1 ? first - 1 : 0;

    const Parameter* start = Param("TRIAL", "ACTUAL_START_FIELD");
    const Parameter* end = Param("TRIAL", "ACTUAL_END_FIELD");
    bool from_trial = false;
    if (start != nullptr && end != nullptr && start->type == 2 && end->type == 2 &&
        start->values.size() >= 2 && end->values.size() >= 2) {
      const long long s =
          static_cast<long long>(start->Unsigned(0)) | (static_cast<long long>(start->Unsigned(1)) << 16);
      const long long e =
          static_cast<long long>(end->Unsigned(0)) | (static_cast<long long>(end->Unsigned(1)) << 16);
      if (e >= s && s >= 0) {
        const long long n = e - s + 1;
        if (n != header_n && !saturated) {
          Warn("TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD give frames " + std::to_string(s) + " to " +
               std::to_string(e) + " (" + std::to_string(n) + " frames) but the header " +
               std::to_string(first) + " to " + std::to_string(last) +
               "; the TRIAL fields are used (as BTK does)");
        }
        claimed = n;
        first_frame = s >= 1 ? s - 1 : 0;
        from_trial = true;
      } else {
        Warn("TRIAL:ACTUAL_END_FIELD (" + std::to_string(e) + ") is before TRIAL:ACTUAL_START_FIELD (" +
             std::to_string(s) + "); ignored");
      }
    }
    if (!from_trial) {
      std::optional<double> count;
      std::string which;
      if (auto lf = First("POINT", "LONG_FRAMES")) {
        count = lf;
        which = "POINT:LONG_FRAMES";
      } else if (auto fr = FirstUnsigned("POINT", "FRAMES")) {
        count = fr;
        which = "POINT:FRAMES";
      }
      if (count) {
        if (!std::isfinite(*count) || *count < 0 || *count > 2147483647.0) {
          Warn(which + " is " + Num(*count) + ", not a frame count; the header's frames are used");
        } else if (static_cast<long long>(*count) != header_n) {
          if (saturated) {
            claimed = static_cast<long long>(*count);
          } else {
            Warn(which + " is " + Num(*count) + " but the header gives frames " + std::to_string(first) +
                 " to " + std::to_string(last) + " (" + std::to_string(header_n) + "); the header is used");
          }
        }
      } else if (saturated && last < first) {
        Warn("header: last frame (" + std::to_string(last) + ") is before the first (" +
             std::to_string(first) + ") and no parameter gives the count; no frames are read");
      }
    }
    if (claimed > std::numeric_limits<int>::max()) claimed = std::numeric_limits<int>::max();
    f_.claimed_frames = static_cast<int>(claimed);
    f_.first_frame = static_cast<int>(std::min<long long>(first_frame, std::numeric_limits<int>::max()));
  }

  void ResolveScales() {
    const int n = f_.num_analog;
    analog_scale_.assign(n, 1.0);
    analog_offset_.assign(n, 0.0);
    gen_scale_ = 1.0;
    unsigned_analog_ = false;
    if (n == 0) return;
    const std::vector<std::string> format = f_.parameters.Strings("ANALOG", "FORMAT");
    if (!format.empty()) {
      if (EqualsIgnoreCase(format[0], "UNSIGNED"))
        unsigned_analog_ = true;
      else if (!EqualsIgnoreCase(format[0], "SIGNED") && !format[0].empty())
        Warn("ANALOG:FORMAT is '" + format[0] + "', expected SIGNED or UNSIGNED; SIGNED is used");
    }
    const std::vector<double> scale = f_.parameters.Numbers("ANALOG", "SCALE");
    if (scale.size() < static_cast<std::size_t>(n)) {
      Warn("ANALOG:SCALE has " + std::to_string(scale.size()) + " values for " + std::to_string(n) +
           " channels; the missing scales are 1");
    }
    for (int c = 0; c < n && c < static_cast<int>(scale.size()); ++c) {
      if (!std::isfinite(scale[c])) {
        Fail("parameter ANALOG:SCALE", "value " + std::to_string(c + 1) + " is " + Num(scale[c]) +
                                           " (a channel scale must be a finite number)");
      }
      analog_scale_[c] = scale[c];
    }
    const std::vector<double> offset = f_.parameters.Numbers("ANALOG", "OFFSET");
    if (offset.size() < static_cast<std::size_t>(n)) {
      Warn("ANALOG:OFFSET has " + std::to_string(offset.size()) + " values for " + std::to_string(n) +
           " channels; the missing offsets are 0");
    }
    const Parameter* offset_param = Param("ANALOG", "OFFSET");
    const bool offset_int = offset_param != nullptr && offset_param->type == 2;
    for (int c = 0; c < n && c < static_cast<int>(offset.size()); ++c) {
      if (!std::isfinite(offset[c])) {
        Fail("parameter ANALOG:OFFSET",
             "value " + std::to_string(c + 1) + " is " + Num(offset[c]) + " (not finite)");
      }
      // Unsigned analog data have unsigned offsets (BTK reads the int16 offsets as uint16 then).
      analog_offset_[c] = unsigned_analog_ && offset_int && offset[c] < 0 ? offset[c] + 65536.0 : offset[c];
    }
    if (auto g = First("ANALOG", "GEN_SCALE")) {
      if (!std::isfinite(*g)) Fail("parameter ANALOG:GEN_SCALE", "is " + Num(*g) + " (not a finite number)");
      if (*g == 0.0) {
        Warn("ANALOG:GEN_SCALE is 0; 1 is used (as BTK does)");
      } else {
        gen_scale_ = *g;
      }
    }
  }

  void ReadData() {
    const std::size_t word = f_.storage == Storage::kFloat ? 4 : 2;
    const std::size_t frame_bytes =
        (4 * static_cast<std::size_t>(f_.num_points) + static_cast<std::size_t>(header_analog_total_)) * word;
    long long frames = f_.claimed_frames;
    if (frame_bytes == 0) {
      f_.num_frames = frames > 0 && f_.num_points == 0 && f_.num_analog == 0 ? 0 : static_cast<int>(frames);
      return;
    }
    if (frames > 0) {
      if (!no_rate_reason_.empty()) {
        Fail("parameter POINT:RATE",
             no_rate_reason_ + ": no usable frame rate (positive, finite, at most 1 MHz)");
      }
      if (header_data_block_ == 0 || data_begin_ < param_end_) {
        Fail("header", "word 9 (the data section's block) is " + std::to_string(header_data_block_) +
                           ", inside the header or the parameter section (which ends at byte " +
                           std::to_string(param_end_) + ", block " + std::to_string(param_end_ / kBlock + 1) +
                           ")");
      }
      if (auto ds = FirstUnsigned("POINT", "DATA_START"); ds && AsCount(*ds) != header_data_block_) {
        Warn("POINT:DATA_START (" + Num(*ds) + ") differs from header word 9 (" +
             std::to_string(header_data_block_) + "); the header is used");
      }
    }
    const std::size_t size = bytes_.size();
    const long long available =
        data_begin_ < size ? static_cast<long long>((size - data_begin_) / frame_bytes) : 0;
    if (frames > available) {
      const long long missing_bytes =
          (frames - available) * static_cast<long long>(frame_bytes) -
          static_cast<long long>(data_begin_ < size ? (size - data_begin_) % frame_bytes : 0);
      f_.cut_at_byte = static_cast<long long>(data_begin_) + available * static_cast<long long>(frame_bytes);
      Warn("data section: byte " + std::to_string(f_.cut_at_byte) + ": the file holds " + std::to_string(available) +
           " whole frames of the " + std::to_string(frames) + " its header claims (" +
           std::to_string(missing_bytes) + " bytes missing); the frames present are read");
      frames = available;
    }
    f_.num_frames = static_cast<int>(frames);
    const std::size_t np = static_cast<std::size_t>(f_.num_points);
    const std::size_t nf = static_cast<std::size_t>(frames);
    f_.xyz_m.assign(nf * np * 3, std::numeric_limits<double>::quiet_NaN());
    f_.residual_m.assign(nf * np, -1.0);
    f_.camera_mask.assign(nf * np, 0);
    const std::size_t na = static_cast<std::size_t>(f_.num_analog);
    const std::size_t per = static_cast<std::size_t>(f_.analog_per_frame);
    f_.analog.assign(nf * per * na, 0.0);

    if (np > 0) {
      const std::vector<std::string> units = f_.parameters.Strings("POINT", "UNITS");
      f_.point_units = units.empty() ? "" : units[0];
      if (f_.point_units.empty()) {
        Warn("POINT:UNITS is missing; mm is assumed");
        f_.point_units = "mm";
      }
      if (!LengthUnitToMetres(f_.point_units, &f_.point_unit_m)) {
        Fail("parameter POINT:UNITS",
             "'" + f_.point_units + "' is not a length unit (expected mm, cm, m or in)");
      }
    } else {
      const std::vector<std::string> units = f_.parameters.Strings("POINT", "UNITS");
      f_.point_units = units.empty() || units[0].empty() ? "mm" : units[0];
      if (!LengthUnitToMetres(f_.point_units, &f_.point_unit_m)) f_.point_unit_m = 0.001;
    }
    const double unit = f_.point_unit_m;
    const double abs_scale = std::fabs(f_.point_scale);
    const Processor proc = f_.processor;
    std::size_t non_finite = 0;
    for (std::size_t fr = 0; fr < nf; ++fr) {
      const std::uint8_t* p = d_ + data_begin_ + fr * frame_bytes;
      for (std::size_t i = 0; i < np; ++i) {
        double x, y, z;
        bool valid;
        int w = 0;
        if (f_.storage == Storage::kFloat) {
          x = DecodeFloat(proc, p);
          y = DecodeFloat(proc, p + 4);
          z = DecodeFloat(proc, p + 8);
          const double wf = DecodeFloat(proc, p + 12);
          // The fourth word is a float holding the 16-bit residual word (BTK FloatFormat).
          valid = wf >= 0.0 && wf < 32768.0;
          if (valid) w = static_cast<int>(wf);
          p += 16;
        } else {
          x = DecodeI16(proc, p) * f_.point_scale;
          y = DecodeI16(proc, p + 2) * f_.point_scale;
          z = DecodeI16(proc, p + 4) * f_.point_scale;
          w = DecodeI16(proc, p + 6);
          valid = w >= 0;
          p += 8;
        }
        if (valid && !(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) {
          valid = false;
          ++non_finite;
        }
        if (!valid) continue;
        const std::size_t k = fr * np + i;
        f_.xyz_m[3 * k] = x * unit;
        f_.xyz_m[3 * k + 1] = y * unit;
        f_.xyz_m[3 * k + 2] = z * unit;
        f_.residual_m[k] = (w & 0xFF) * abs_scale * unit;
        f_.camera_mask[k] = static_cast<std::uint8_t>((w >> 8) & 0x7F);
      }
      double* out = f_.analog.data() + fr * per * na;
      for (std::size_t s = 0; s < per; ++s) {
        for (std::size_t c = 0; c < na; ++c) {
          double raw;
          if (f_.storage == Storage::kFloat) {
            raw = DecodeFloat(proc, p);
            p += 4;
          } else {
            raw = unsigned_analog_ ? static_cast<double>(DecodeU16(proc, p))
                                   : static_cast<double>(DecodeI16(proc, p));
            p += 2;
          }
          *out++ = (raw - analog_offset_[c]) * analog_scale_[c] * gen_scale_;
        }
      }
    }
    if (non_finite > 0) {
      Warn("data section: " + std::to_string(non_finite) +
           " point samples with non-finite coordinates are invalid");
    }
  }

  // Labels of `count` items from GROUP:LABELS(2, 3, ...), padded with "uname*N".
  std::vector<std::string> Labels(const char* group, int count) {
    std::vector<std::string> labels = f_.parameters.Strings(group, "LABELS");
    if (count > 0 && labels.size() < static_cast<std::size_t>(count)) {
      Warn(std::string(group) + ":LABELS has " + std::to_string(labels.size()) + " labels for " +
           std::to_string(count) + " " + (std::string(group) == "POINT" ? "points" : "channels") +
           "; the others are named uname*N");
    }
    labels.resize(static_cast<std::size_t>(count));
    std::unordered_map<std::string, int> seen;
    for (int i = 0; i < count; ++i) {
      if (labels[i].empty()) labels[i] = "uname*" + std::to_string(i + 1);
      auto [it, inserted] = seen.emplace(labels[i], i);
      if (!inserted) {
        Warn(std::string(group) + ":LABELS: '" + labels[i] + "' is used by " +
             std::string(group == std::string("POINT") ? "points" : "channels") + " " +
             std::to_string(it->second) + " and " + std::to_string(i) + " (0-based); both are kept");
      }
    }
    return labels;
  }

  void ReadLabels() {
    f_.point_labels = Labels("POINT", f_.num_points);
    f_.analog_labels = Labels("ANALOG", f_.num_analog);
    f_.analog_units = f_.parameters.Strings("ANALOG", "UNITS");
    f_.analog_units.resize(static_cast<std::size_t>(f_.num_analog));
  }

  void ReadEvents() {
    const Group* group = f_.parameters.FindGroup("EVENT");
    if (group == nullptr) group = f_.parameters.FindGroup("EVENTS");  // BKIN Dexterit-E (BTK)
    if (group != nullptr) {
      const std::string g = group->name;
      const Parameter* used_p = f_.parameters.Find(g, "USED");
      const double used_value =
          used_p != nullptr && used_p->type != -1 && !used_p->values.empty() ? used_p->Unsigned(0) : 0;
      const long long used = AsCount(used_value);
      if (used_value != 0 && used < 0) Warn(g + ":USED is not an event count; the header events are used");
      if (used > 0) {
        const std::vector<std::string> labels = f_.parameters.Strings(g, "LABELS");
        const std::vector<std::string> contexts = f_.parameters.Strings(g, "CONTEXTS");
        const std::vector<double> times = f_.parameters.Numbers(g, "TIMES");
        const std::size_t n = static_cast<std::size_t>(used);
        if (times.size() < 2 * n) {
          Warn(g + ":TIMES has " + std::to_string(times.size()) + " values for " + std::to_string(n) +
               " events ([minutes, seconds] each); events without a time are dropped");
        }
        for (std::size_t i = 0; i < n && 2 * i + 1 < times.size(); ++i) {
          Event e;
          e.label = i < labels.size() && !labels[i].empty() ? labels[i] : "uname*" + std::to_string(i + 1);
          e.context = i < contexts.size() ? contexts[i] : "";
          e.time_s = 60.0 * times[2 * i] + times[2 * i + 1];
          if (!std::isfinite(e.time_s)) {
            Warn(g + ":TIMES: event " + std::to_string(i) + " ('" + e.label +
                 "') has a non-finite time; dropped");
            continue;
          }
          f_.events.push_back(e);
        }
        return;
      }
    }
    // Header events: word 150 = 12345 when the labels have 4 characters (else 2, old files).
    const int count = U16(300);
    if (count == 0) return;
    int n = count;
    if (n > 18) {
      Warn("header: word 151 gives " + std::to_string(count) + " events, at most 18 fit; 18 are read");
      n = 18;
    }
    const std::size_t label_len = U16(298) == 12345 ? 4 : 2;
    for (int i = 0; i < n; ++i) {
      Event e;
      e.time_s = F32(304 + 4 * static_cast<std::size_t>(i));
      e.label = TrimC3dString(std::string_view(reinterpret_cast<const char*>(d_ + 396 + 4 * i), label_len));
      if (e.label.empty()) e.label = "uname*" + std::to_string(i + 1);
      if (!std::isfinite(e.time_s)) {
        Warn("header: event " + std::to_string(i) + " ('" + e.label + "') has a non-finite time; dropped");
        continue;
      }
      f_.events.push_back(e);
    }
  }

  const std::vector<std::uint8_t>& bytes_;
  const std::uint8_t* d_;
  C3dFile f_;
  std::size_t param_begin_{0}, param_end_{0}, data_begin_{0};
  int header_points_{0}, header_analog_total_{0}, header_first_{0}, header_last_{0};
  int header_data_block_{0}, header_analog_per_frame_{0};
  double header_scale_{0}, header_rate_{0};
  std::string no_rate_reason_;
  std::vector<double> analog_scale_, analog_offset_;
  double gen_scale_{1.0};
  bool unsigned_analog_{false};
};

}  // namespace

C3dFile ParseC3d(const std::vector<std::uint8_t>& bytes, const std::string& source) {
  return Reader(bytes, source).Run();
}

C3dFile ReadC3d(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open the file");
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error(path + ": cannot tell the file's size");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw Error(path + ": read error");
  return ParseC3d(bytes, path);
}

}  // namespace slb::analysis::c3d
