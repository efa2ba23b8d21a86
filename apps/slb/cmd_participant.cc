// slb participant add|list: manage the participants table of a study database (lib/store).
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "common/error.h"
#include "store/database.h"

namespace {

constexpr const char* kUsage =
    "usage: slb participant add  --db FILE --id ID --height M --mass KG [--age Y] [--sex F|M|X]\n"
    "       slb participant list --db FILE [--json]\n"
    "\n"
    "  add   adds one participant (height 0.5-2.5 m, mass 20-300 kg, age 0-150 years);\n"
    "        creates the database if FILE does not exist; refuses a duplicate id\n"
    "  list  prints the participants in id order (a table, or a JSON array with --json)\n";

// --name value pairs and bare --flags; every option at most once.
std::map<std::string, std::string> ParseOptions(const std::vector<std::string>& args,
                                                const std::vector<std::string>& valued,
                                                const std::vector<std::string>& flags) {
  std::map<std::string, std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool is_valued = std::find(valued.begin(), valued.end(), a) != valued.end();
    const bool is_flag = std::find(flags.begin(), flags.end(), a) != flags.end();
    if (!is_valued && !is_flag) throw slb::Error("unknown argument '" + a + "' (slb participant --help)");
    if (out.count(a)) throw slb::Error(a + " given twice");
    if (is_flag) {
      out[a] = "";
      continue;
    }
    if (i + 1 >= args.size()) throw slb::Error(a + " needs a value");
    out[a] = args[++i];
  }
  return out;
}

const std::string& Required(const std::map<std::string, std::string>& options, const std::string& name,
                            const char* what) {
  const auto it = options.find(name);
  if (it == options.end()) throw slb::Error("missing " + name + " (" + what + ")");
  return it->second;
}

double Number(const std::string& option, const std::string& text, const char* unit) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw slb::Error(option + ": '" + text + "' is not a number (expected " + unit + ")");
  }
  return value;
}

int Add(const std::vector<std::string>& args) {
  const auto options =
      ParseOptions(args, {"--db", "--id", "--height", "--mass", "--age", "--sex"}, {});
  const std::string& db_path = Required(options, "--db", "database file");
  slb::store::Participant p;
  p.id = Required(options, "--id", "participant id");
  p.height_m = Number("--height", Required(options, "--height", "body height in m"), "metres");
  p.mass_kg = Number("--mass", Required(options, "--mass", "body mass in kg"), "kilograms");
  if (options.count("--age")) p.age_y = Number("--age", options.at("--age"), "years");
  if (options.count("--sex")) p.sex = options.at("--sex");
  slb::store::ValidateParticipant(p);  // before the file is opened: bad input leaves it as it was
  slb::store::Database db(db_path);
  db.AddParticipant(p);
  std::printf("added participant %s to %s\n", p.id.c_str(), db_path.c_str());
  return 0;
}

int List(const std::vector<std::string>& args) {
  const auto options = ParseOptions(args, {"--db"}, {"--json"});
  slb::store::OpenOptions ro;
  ro.read_only = true;
  slb::store::Database db(Required(options, "--db", "database file"), ro);
  const auto participants = db.ListParticipants();
  if (options.count("--json")) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : participants) {
      nlohmann::json row{{"id", p.id}, {"height_m", p.height_m}, {"mass_kg", p.mass_kg},
                         {"age_y", nullptr}, {"sex", nullptr}, {"created_utc", p.created_utc}};
      if (p.age_y) row["age_y"] = *p.age_y;
      if (p.sex) row["sex"] = *p.sex;
      out.push_back(std::move(row));
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%-12s %9s %8s %6s %4s  %s\n", "id", "height_m", "mass_kg", "age_y", "sex", "created_utc");
  for (const auto& p : participants) {
    const std::string age = p.age_y ? std::to_string(static_cast<int>(*p.age_y + 0.5)) : "-";
    std::printf("%-12s %9.3f %8.1f %6s %4s  %s\n", p.id.c_str(), p.height_m, p.mass_kg, age.c_str(),
                p.sex.value_or("-").c_str(), p.created_utc.c_str());
  }
  std::printf("%zu participant%s\n", participants.size(), participants.size() == 1 ? "" : "s");
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return slb::cli::RunSubcommands(args, "participant", kUsage, {{"add", Add}, {"list", List}});
}

const slb::cli::Registrar kRegistrar({"participant", "add or list the participants of a study database", Run});

}  // namespace
