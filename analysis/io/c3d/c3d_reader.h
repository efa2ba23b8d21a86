// Reading C3D motion-capture files (our own reader; Debian packages none). Header, parameter
// section and data of any of the three processor types (binary.h), integer or float storage.
//
// What the data mean, and where each convention comes from (C3D manual = "The C3D File Format
// User Guide", Motion Lab Systems; ezc3d = pyomeca/ezc3d; BTK = Biomechanical-ToolKit/BTKCore):
// - Header (512-byte block 1, 16-bit words, C3D manual and ezc3d Header::read): byte 0 the
//   parameter-section block (1-based), byte 1 the key 0x50; word 2 points per frame; word 3 analog
//   values per frame (channels x samples); words 4/5 first/last frame (1-based); words 7-8 the
//   point scale (float; negative = float storage); word 9 the data block; word 10 analog samples
//   per frame; words 11-12 the frame rate; word 150 = 12345 when 4-character event labels are
//   used, word 151 the number of header events (<= 18), words 153-188 their times (s), bytes
//   376.. their display flags, words 199-234 their labels.
// - Frames: n = last - first + 1 from the header. A 16-bit header saturates at 65535, so a longer
//   file carries its count elsewhere: TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit
//   words each, low word first; BTK btkC3DFileIO), POINT:LONG_FRAMES or POINT:FRAMES stored as a
//   float (ezc3d, Vicon), or POINT:FRAMES as an unsigned 16-bit integer. We use the TRIAL fields
//   when present, else a POINT count when the header is saturated; disagreements are warnings.
//   first_frame is the header's first frame minus one (0-based, as ezc3d reports it).
// - Points: x, y, z and a fourth word per point and frame. Integer storage: int16 x POINT:SCALE;
//   float storage: float32 as stored (the scale only converts residuals). The fourth word (int16,
//   or a float holding that integer value, BTK FloatFormat::ReadPoint): negative = invalid point;
//   otherwise low byte = residual / |scale| (unsigned, C3D manual), high byte bits 0-6 = the mask
//   of cameras that saw the point. Invalid points are NaN, residual -1. POINT:UNITS "mm", "cm",
//   "m" or "in" (missing: mm, warned); everything here is converted to metres.
// - Analog: value = (raw - ANALOG:OFFSET[c]) x ANALOG:SCALE[c] x ANALOG:GEN_SCALE (C3D manual,
//   BTK). Integer storage reads int16, or uint16 when ANALOG:FORMAT is "UNSIGNED" (the offsets
//   then read as unsigned too, BTK). Analog values keep the channel's own units (ANALOG:UNITS).
//   The analog rate is the point rate x samples per frame; ANALOG:RATE is checked against it.
// - Labels: NUL- or space-padded; trailing padding is removed; arrays longer than 255 continue in
//   LABELS2, LABELS3, ... (BTK). Missing labels are named "uname*N" (1-based, as BTK names them);
//   duplicates are kept and warned about.
// - Events: the EVENT group when EVENT:USED > 0 (TIMES holds [minutes, seconds] pairs, BTK),
//   otherwise the header events (context "").
// Errors (slb::Error) read "FILE: block: what", e.g. "walk.c3d: header: byte 2 is 0x00, expected
// 0x50 (not a C3D file)" or "walk.c3d: parameter POINT:RATE: NaN (a frame rate must be a positive
// finite number)". Every pointer, count and size is checked against the file's length before it is
// used, so allocations never exceed a small multiple of the file size. A file shorter than its
// header claims is read as far as whole frames go, with a warning.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/io/c3d/binary.h"
#include "analysis/io/c3d/parameters.h"

namespace slb::analysis::c3d {

enum class Storage { kFloat, kInt };

/// "float" or "int" (the `slb c3d info` contract).
const char* StorageName(Storage s);

struct Event {
  std::string label;
  std::string context;
  double time_s{0.0};
};

struct C3dFile {
  std::string source;  // file name used in messages
  Processor processor{Processor::kIntel};
  Storage storage{Storage::kFloat};
  double point_scale{-1.0};  // as in the header: negative = float storage

  // Points (markers and model outputs), frames x points.
  int num_points{0};
  int num_frames{0};      // frames actually read (<= the count the file claims)
  long long cut_at_byte{-1};  // the file ends before the frames its header claims: the first missing byte; -1 when whole
  int claimed_frames{0};  // frames the header / parameters promise
  int first_frame{0};     // 0-based
  double point_rate_hz{0.0};
  std::string point_units;  // as written ("mm", "m", ...)
  double point_unit_m{0.001};
  std::vector<std::string> point_labels;
  std::vector<double> xyz_m;              // [(frame * num_points + point) * 3 + axis], NaN when invalid
  std::vector<double> residual_m;         // [frame * num_points + point], -1 when invalid
  std::vector<std::uint8_t> camera_mask;  // [frame * num_points + point], bits 0-6

  // Analog channels, samples x channels (samples = num_frames x analog_per_frame).
  int num_analog{0};
  int analog_per_frame{0};
  double analog_rate_hz{0.0};
  std::vector<std::string> analog_labels;
  std::vector<std::string> analog_units;
  std::vector<double> analog;  // [sample * num_analog + channel], in the channel's units

  std::vector<Event> events;
  Parameters parameters;
  std::vector<std::string> warnings;

  int num_analog_samples() const { return num_frames * analog_per_frame; }
  bool Valid(int frame, int point) const {
    return residual_m[static_cast<std::size_t>(frame) * num_points + point] >= 0;
  }
  Eigen::Vector3d Point(int frame, int point) const {
    const double* p = &xyz_m[(static_cast<std::size_t>(frame) * num_points + point) * 3];
    return {p[0], p[1], p[2]};
  }
  double Residual(int frame, int point) const {
    return residual_m[static_cast<std::size_t>(frame) * num_points + point];
  }
  double Analog(int sample, int channel) const {
    return analog[static_cast<std::size_t>(sample) * num_analog + channel];
  }
};

/// Parses a whole C3D file held in memory. Throws slb::Error for input that cannot be read.
C3dFile ParseC3d(const std::vector<std::uint8_t>& bytes, const std::string& source);

/// Reads and parses the file at `path` (the path names it in messages).
C3dFile ReadC3d(const std::string& path);

/// Metres per unit of a POINT:UNITS text ("mm", "cm", "m", "in"); false when unknown.
bool LengthUnitToMetres(const std::string& unit, double* metres);

}  // namespace slb::analysis::c3d
