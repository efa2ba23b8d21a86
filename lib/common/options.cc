#include "common/options.h"

#include <boost/program_options.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <variant>

#include "common/error.h"
#include "common/numbers.h"
#include "common/text.h"

namespace po = boost::program_options;

namespace slb {

std::string VersionText() { return std::string("slbalance ") + SLB_VERSION; }

// One option: how to print it and how to store its text into the caller's variable.
struct Options::Spec {
  std::string name, value_name, help, default_text;
  bool flag{false}, required{false}, numeric{false}, printable{false};
  double lo{-std::numeric_limits<double>::max()}, hi{std::numeric_limits<double>::max()};
  std::function<void(const std::string& text, const Spec& spec)> store;
  bool* flag_target{nullptr};
};

namespace {

template <typename T>
struct Unwrap {
  using type = T;
  static constexpr bool optional = false;
};
template <typename T>
struct Unwrap<std::optional<T>> {
  using type = T;
  static constexpr bool optional = true;
};

template <typename T>
T Convert(const std::string& text, const std::string& what, double lo, double hi) {
  if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, std::filesystem::path>) {
    return T(text);
  } else if constexpr (std::is_same_v<T, double>) {
    return ParseNumber(text, what, lo, hi);
  } else if constexpr (std::is_unsigned_v<T>) {
    const double l = std::max(lo, 0.0), h = std::min(hi, static_cast<double>(std::numeric_limits<T>::max()));
    return static_cast<T>(ParseUnsigned(text, what, static_cast<std::uint64_t>(l),
                                        h >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max()
                                                    : static_cast<std::uint64_t>(h)));
  } else {
    const double l = std::max(lo, static_cast<double>(std::numeric_limits<T>::lowest()));
    const double h = std::min(hi, static_cast<double>(std::numeric_limits<T>::max()));
    return static_cast<T>(ParseInteger(text, what, static_cast<std::int64_t>(l), static_cast<std::int64_t>(h)));
  }
}

template <typename T>
std::string DefaultText(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    return v.string();
  } else if constexpr (std::is_floating_point_v<T>) {
    return FormatNumber(v);
  } else {
    return std::to_string(v);
  }
}

}  // namespace

Options::Options(std::string command, std::string synopsis, std::string about)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), about_(std::move(about)) {}

Options::~Options() = default;

Options::Spec& Options::Add(const std::string& name, const std::string& value_name, const std::string& help) {
  for (const auto& s : specs_) SLB_DEMAND(s->name != name, "an option is declared twice");
  specs_.push_back(std::make_unique<Spec>());
  Spec& s = *specs_.back();
  s.name = name;
  s.value_name = value_name;
  s.help = help;
  return s;
}

Options& Options::Flag(const std::string& name, bool* target, const std::string& help) {
  Spec& s = Add(name, "", help);
  s.flag = true;
  s.flag_target = target;
  return *this;
}

template <typename T>
Options& Options::Value(const std::string& name, T* target, const std::string& value_name, const std::string& help) {
  using V = typename Unwrap<T>::type;
  Spec& s = Add(name, value_name, help);
  s.numeric = !std::is_same_v<V, std::string> && !std::is_same_v<V, std::filesystem::path>;
  if constexpr (Unwrap<T>::optional) {
    if (target->has_value()) s.default_text = DefaultText(**target);
  } else {
    s.default_text = DefaultText(*target);
  }
  s.store = [target](const std::string& text, const Spec& spec) {
    if (spec.printable) RequirePrintable(text, "--" + spec.name);
    *target = Convert<V>(text, "--" + spec.name, spec.lo, spec.hi);
  };
  return *this;
}

template Options& Options::Value(const std::string&, std::string*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, std::filesystem::path*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, double*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, int*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, long*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, long long*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, unsigned long*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, unsigned long long*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, std::optional<std::string>*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, std::optional<double>*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, std::optional<int>*, const std::string&, const std::string&);
template Options& Options::Value(const std::string&, std::optional<long>*, const std::string&, const std::string&);

Options& Options::AddChoice(const std::string& name, std::vector<std::string> words, const std::string& default_word,
                            const std::string& help, std::function<void(std::size_t)> set) {
  std::string bar, list;
  for (const std::string& w : words) {
    bar += (bar.empty() ? "" : "|") + w;
    list += (list.empty() ? "" : ", ") + w;
  }
  Spec& s = Add(name, bar, help);
  s.default_text = default_word;
  s.store = [words = std::move(words), list, set = std::move(set)](const std::string& text, const Spec& spec) {
    for (std::size_t k = 0; k < words.size(); ++k) {
      if (words[k] == text) return set(k);
    }
    throw Error("--" + spec.name + ": '" + Escaped(text) + "' is not one of " + list);
  };
  return *this;
}

Options& Options::Range(double lo, double hi) {
  SLB_DEMAND(!specs_.empty() && specs_.back()->numeric, "Range() follows a numeric option");
  specs_.back()->lo = lo;
  specs_.back()->hi = hi;
  return *this;
}

Options& Options::Required() {
  SLB_DEMAND(!specs_.empty(), "Required() follows an option");
  specs_.back()->required = true;
  specs_.back()->default_text.clear();
  return *this;
}

Options& Options::Printable() {
  SLB_DEMAND(!specs_.empty() && !specs_.back()->flag && !specs_.back()->numeric, "Printable() follows a text option");
  specs_.back()->printable = true;
  return *this;
}

Options& Options::Positional(const std::string& value_name, std::vector<std::string>* target, const std::string& help,
                             int min_count, int max_count) {
  positional_ = PositionalSpec{value_name, help, target, min_count, max_count};
  return *this;
}

std::string Options::Help() const {
  std::ostringstream out;
  out << "usage: " << command_ << (synopsis_.empty() ? "" : " ") << synopsis_ << "\n";
  if (!about_.empty()) {
    out << "\n";
    std::istringstream lines(about_);
    for (std::string line; std::getline(lines, line);) out << (line.empty() ? "" : "  ") << line << "\n";
  }
  std::vector<std::pair<std::string, std::string>> rows;
  if (positional_) rows.emplace_back(positional_->value_name, positional_->help);
  for (const auto& s : specs_) {
    std::string text = s->help;
    if (s->numeric && (s->lo > -std::numeric_limits<double>::max() || s->hi < std::numeric_limits<double>::max())) {
      text += "; " + FormatNumber(s->lo) + " .. " + FormatNumber(s->hi);
    }
    if (s->required) {
      text += "; required";
    } else if (!s->flag && !s->default_text.empty()) {
      text += "; default " + s->default_text;
    }
    rows.emplace_back("--" + s->name + (s->flag ? "" : " " + s->value_name), text);
  }
  rows.emplace_back("-h, --help", "this help");
  rows.emplace_back("--version", "the toolkit's version");
  std::size_t width = 0;
  for (const auto& [k, v] : rows) width = std::max(width, k.size());
  out << "\noptions:\n";
  for (const auto& [k, v] : rows) out << "  " << k << std::string(width - k.size() + 2, ' ') << v << "\n";
  return out.str();
}

bool Options::Parse(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      std::fputs(Help().c_str(), stdout);
      return false;
    }
    if (a == "--version") {
      std::printf("%s\n", VersionText().c_str());
      return false;
    }
  }
  po::options_description desc;
  for (const auto& s : specs_) {
    if (s->flag) {
      desc.add_options()(s->name.c_str(), s->help.c_str());
    } else {
      desc.add_options()(s->name.c_str(), po::value<std::string>(), s->help.c_str());
    }
  }
  if (positional_) desc.add_options()("positional-words", po::value<std::vector<std::string>>(), "");
  po::positional_options_description pos;
  if (positional_) pos.add("positional-words", -1);
  po::variables_map vm;
  const std::string hint = " (" + command_ + " --help)";
  try {
    po::store(po::command_line_parser(args).options(desc).positional(pos).style(po::command_line_style::unix_style ^
                                                                                   po::command_line_style::allow_guessing)
                  .run(),
              vm);
  } catch (const po::unknown_option& e) {
    throw Error("unknown argument '" + e.get_option_name() + "'" + hint);
  } catch (const po::invalid_command_line_syntax& e) {
    if (e.kind() == po::invalid_syntax::missing_parameter) throw Error(e.get_option_name() + " needs a value" + hint);
    throw Error(std::string(e.what()) + hint);
  } catch (const po::multiple_occurrences& e) {
    throw Error(std::string("--") + e.get_option_name().substr(e.get_option_name().find_first_not_of('-')) +
                " given twice" + hint);
  } catch (const po::too_many_positional_options_error&) {
    throw Error("unexpected argument" + hint);
  } catch (const po::error& e) {
    throw Error(std::string(e.what()) + hint);
  }
  given_.clear();
  for (const auto& s : specs_) {
    if (vm.count(s->name) == 0) {
      if (s->required) throw Error("missing --" + s->name + " " + s->value_name + " (" + s->help + ")" + hint);
      continue;
    }
    given_.push_back(s->name);
    if (s->flag) {
      if (s->flag_target != nullptr) *s->flag_target = true;
    } else {
      s->store(vm[s->name].as<std::string>(), *s);
    }
  }
  if (positional_) {
    std::vector<std::string> words;
    if (vm.count("positional-words")) words = vm["positional-words"].as<std::vector<std::string>>();
    for (const auto& w : words) {
      if (!w.empty() && w[0] == '-' && w.size() > 1) throw Error("unknown argument '" + w + "'" + hint);
    }
    const int n = static_cast<int>(words.size());
    if (n < positional_->min_count) throw Error("missing " + positional_->value_name + " (" + positional_->help + ")" + hint);
    if (positional_->max_count >= 0 && n > positional_->max_count) throw Error("unexpected argument '" + words.back() + "'" + hint);
    *positional_->target = words;
  }
  return true;
}

bool Options::Given(const std::string& name) const {
  return std::find(given_.begin(), given_.end(), name) != given_.end();
}

}  // namespace slb
