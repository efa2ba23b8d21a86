// The one command-line parser of every `slb` sub-command and of both processes, on
// Boost.Program_options. Every value goes through the one number parser (common/numbers.h) with its
// range, so an error names the option, quotes the text and says what was expected; defaults are
// printed as written (73.7, not 73.700000000000003); every command answers --help (on stdout, exit
// 0) and --version in one style:
//
//   usage: slb participant add --db FILE --id ID --height M --mass KG [--age Y]
//
//     Adds one participant ...
//
//   options:
//     --db FILE     study database (created if missing); required
//     --height M    height, m; 0.5 .. 2.5; required
//     --seed N      virtual participant seed; default 1
//     --condition HOnly|NoComp|Comp   the condition; default Comp
//     -h, --help    this help
//     --version     the toolkit's version
//
// Errors (unknown, repeated or missing options, bad values) are slb::Error; the program's main
// prints them on stderr with a pointer to --help and exits non-zero.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace slb {

/// "slbalance 0.1.0": the toolkit's version (CMake's project version).
std::string VersionText();

class Options {
 public:
  /// `command`: "slb report", "slb-lab"; `synopsis`: the usage line after it; `about`: what it does.
  Options(std::string command, std::string synopsis, std::string about = "");
  ~Options();
  Options(const Options&) = delete;
  Options& operator=(const Options&) = delete;

  /// --name without a value; sets *target true when given.
  Options& Flag(const std::string& name, bool* target, const std::string& help);
  /// --name VALUE. T: std::string, std::filesystem::path, double, int, std::int64_t, std::uint64_t, or std::optional of one
  /// of them (left empty when not given). The target's value before Parse is the default.
  template <typename T>
  Options& Value(const std::string& name, T* target, const std::string& value_name, const std::string& help);
  /// --name WORD, one of `choices` by their words `name(choice)` (a vocabulary: model::kConditions
  /// with model::ConditionName); the help lists the words, the target's value before Parse is the
  /// default, and any other word is refused with the list ("--condition: 'Passive' is not one of
  /// HOnly, NoComp, Comp").
  template <typename E, std::size_t N, typename NameFn>
  Options& Choice(const std::string& name, E* target, const E (&choices)[N], NameFn word, const std::string& help) {
    std::vector<std::string> words;
    std::string default_word;
    for (const E c : choices) {
      words.emplace_back(word(c));
      if (c == *target) default_word = words.back();
    }
    std::vector<E> values(std::begin(choices), std::end(choices));
    return AddChoice(name, std::move(words), default_word, help,
                     [target, values](std::size_t k) { *target = values[k]; });
  }
  /// Bounds of the last numeric option added (inclusive).
  Options& Range(double lo, double hi);
  /// The last option added must be given.
  Options& Required();
  /// The last option added (a name or a note) must be printable text (common/text.h): a NUL, an
  /// ANSI escape or another control character is refused with the text shown escaped.
  Options& Printable();
  /// Words that are not options (files), in order, into *target; at least `min_count`.
  Options& Positional(const std::string& value_name, std::vector<std::string>* target, const std::string& help,
                      int min_count = 0, int max_count = -1);

  /// Parses `args` (the words after the command). False when --help or --version was asked and
  /// answered on stdout: the caller returns 0. Throws slb::Error on bad input.
  bool Parse(const std::vector<std::string>& args);
  /// Whether --name was given (after Parse).
  bool Given(const std::string& name) const;
  std::string Help() const;

 private:
  struct Spec;
  Spec& Add(const std::string& name, const std::string& value_name, const std::string& help);
  Options& AddChoice(const std::string& name, std::vector<std::string> words, const std::string& default_word,
                     const std::string& help, std::function<void(std::size_t)> set);
  std::string command_, synopsis_, about_;
  std::vector<std::unique_ptr<Spec>> specs_;
  std::vector<std::string> given_;
  struct PositionalSpec {
    std::string value_name, help;
    std::vector<std::string>* target{nullptr};
    int min_count{0}, max_count{-1};
  };
  std::optional<PositionalSpec> positional_;
};

}  // namespace slb
