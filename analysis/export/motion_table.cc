#include "analysis/export/motion_table.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "analysis/io/csv.h"
#include "common/error.h"
#include "common/sample_step.h"

namespace slb::analysis::bids {
namespace {

std::ofstream OpenForWrite(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path.string() + ": cannot create file");
  return out;
}

void Close(std::ofstream* out, const std::filesystem::path& path) {
  out->close();
  if (!*out) throw Error(path.string() + ": write failed (disk full?)");
}

}  // namespace

std::string Cell(double value) { return std::isfinite(value) ? FormatNumber(value) : "n/a"; }

double MotionTable::NominalRateHz() const {
  const std::int64_t median = MedianStepUs(utime);
  return median > 0 ? 1e6 / static_cast<double>(median) : 0.0;
}

void WriteTsv(const std::filesystem::path& path, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows) {
  std::ofstream out = OpenForWrite(path);
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      SLB_DEMAND(cells[c].find_first_of("\t\n\r") == std::string::npos,
                 "a TSV cell holds a tab or line break");
      out << (c ? "\t" : "") << cells[c];
    }
    out << '\n';
  };
  line(header);
  for (const auto& r : rows) {
    SLB_DEMAND(r.size() == header.size(), "TSV row width differs from the header");
    line(r);
  }
  Close(&out, path);
}

void WriteJson(const std::filesystem::path& path, const nlohmann::json& json) {
  std::ofstream out = OpenForWrite(path);
  out << json.dump(2) << '\n';
  Close(&out, path);
}

void WriteMotionTable(const MotionTable& table, const std::filesystem::path& stem,
                      const std::string& task_name, const std::string& task_description) {
  SLB_DEMAND(!table.empty(), "an empty motion table is not written");
  SLB_DEMAND(table.rows.size() == table.utime.size(), "motion table rows and times differ");
  const std::filesystem::path base = stem.parent_path(), name = stem.filename();
  const auto file = [&](const char* suffix) { return base / (name.string() + suffix); };

  // _motion.tsv: headerless, LATENCY last.
  {
    const std::filesystem::path path = file("_motion.tsv");
    std::ofstream out = OpenForWrite(path);
    std::string line;
    const std::int64_t t0 = table.utime.front();
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      SLB_DEMAND(table.rows[i].size() == table.channels.size(),
                 "motion table row width differs from its channels");
      line.clear();
      for (const double v : table.rows[i]) {
        line += Cell(v);
        line += '\t';
      }
      line += FormatNumber(static_cast<double>(table.utime[i] - t0) / 1e6);  // correctly rounded
      line += '\n';
      out << line;
    }
    Close(&out, path);
  }
  // _channels.tsv
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, int> counts;
  for (const Channel& c : table.channels) {
    rows.push_back({c.name, c.component, c.type, c.tracked_point, c.units, c.description});
    ++counts[c.type];
  }
  rows.push_back(
      {table.tracksys + "_latency", "n/a", "LATENCY", "n/a", "s", "time of the sample from the first one"});
  ++counts["LATENCY"];
  WriteTsv(file("_channels.tsv"), {"name", "component", "type", "tracked_point", "units", "description"},
           rows);
  // _motion.json
  const double fs = table.NominalRateHz();
  const double span_s = 1e-6 * static_cast<double>(table.utime.back() - table.utime.front());
  nlohmann::json j;
  j["TaskName"] = task_name;
  j["TaskDescription"] = task_description;
  j["TrackingSystemName"] = table.system_name;
  j["Manufacturer"] = table.manufacturer;
  if (!table.model_name.empty()) j["ManufacturersModelName"] = table.model_name;
  j["SamplingFrequency"] = fs > 0.0 ? fs : 1.0;  // one sample: the rate is not measurable
  if (span_s > 0.0) j["SamplingFrequencyEffective"] = static_cast<double>(table.utime.size() - 1) / span_s;
  j["RecordingDuration"] = span_s + (fs > 0.0 ? 1.0 / fs : 0.0);
  j["RecordingType"] = "continuous";
  j["MotionChannelCount"] = static_cast<int>(table.channels.size()) + 1;
  j["TrackedPointsCount"] = table.tracked_points;
  for (const auto& [type, count] : counts) j[type + "ChannelCount"] = count;
  j["MissingValues"] = "n/a";
  j["SoftwareFilters"] = "n/a";
  WriteJson(file("_motion.json"), j);
}

}  // namespace slb::analysis::bids
