#include "analysis/export/motion_table.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "analysis/io/csv.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/sample_step.h"

namespace slb::analysis::bids {
std::string Cell(double value) { return std::isfinite(value) ? FormatNumber(value) : "n/a"; }

double MotionTable::NominalRateHz() const {
  const std::int64_t median = MedianStepUs(utime);
  return median > 0 ? 1e6 / static_cast<double>(median) : 0.0;
}

void WriteTsv(const std::filesystem::path& path, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows) {
  DelimitedWriter w(header, Delimited::kTsv);
  for (const auto& r : rows) w.AddRow(r);
  w.WriteTo(path);
}

void WriteMotionTable(const MotionTable& table, const std::filesystem::path& stem,
                      const std::string& task_name, const std::string& task_description) {
  SLB_DEMAND(!table.empty(), "an empty motion table is not written");
  SLB_DEMAND(table.rows.size() == table.utime.size(), "motion table rows and times differ");
  const std::filesystem::path base = stem.parent_path(), name = stem.filename();
  const auto file = [&](const char* suffix) { return base / (name.string() + suffix); };

  // _motion.tsv: headerless, LATENCY last.
  {
    std::vector<std::string> names;
    for (const Channel& c : table.channels) names.push_back(c.name);
    names.push_back(table.tracksys + "_latency");
    DelimitedWriter w(names, Delimited::kTsv, /*header_row=*/false);
    std::vector<std::string> cells(names.size());
    const std::int64_t t0 = table.utime.front();
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      SLB_DEMAND(table.rows[i].size() == table.channels.size(),
                 "motion table row width differs from its channels");
      for (std::size_t c = 0; c < table.channels.size(); ++c) cells[c] = Cell(table.rows[i][c]);
      cells.back() = FormatNumber(static_cast<double>(table.utime[i] - t0) / 1e6);  // correctly rounded
      w.AddRow(cells);
    }
    w.WriteTo(file("_motion.tsv"));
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
  WriteJsonFile(file("_motion.json"), j);
}

}  // namespace slb::analysis::bids
