// cli/number_flags.h: the strict numeric validators and the pass that gives every numeric
// flag one.
#include "cli/number_flags.h"

#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace cli {

namespace {

// The name check_every_number() looks for: an option that has it is checked already.
const char* const kNumberValidator = "loadkit-number";

// "-007" -> negative, 7; false unless the text is an optional '-' and decimal digits whose
// magnitude fits 64 bits.
bool parse_decimal(const std::string& s, bool* negative, std::uint64_t* magnitude) {
  std::size_t i = 0;
  *negative = !s.empty() && s[0] == '-';
  if (*negative) i = 1;
  if (i == s.size()) return false;
  std::uint64_t v = 0;
  for (; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    const std::uint64_t d = static_cast<std::uint64_t>(s[i] - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10) return false;  // overflow
    v = v * 10 + d;
  }
  *magnitude = v;
  return true;
}

std::string shown(const std::string& s) {
  // a value is shown as given, shortened if huge (the error stays one readable line)
  constexpr std::size_t kShownChars = 40;
  std::string out = s.size() > kShownChars ? s.substr(0, kShownChars) + "..." : s;
  for (char& c : out)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return out.empty() ? "''" : out;
}

std::string number_text(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

}  // namespace

CLI::Validator integer(std::int64_t lo, std::uint64_t hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  auto check = [lo, hi, range](std::string& s) -> std::string {
    bool negative = false;
    std::uint64_t mag = 0;
    bool ok = parse_decimal(s, &negative, &mag);
    if (ok && negative) {
      // -mag >= lo, computed without overflow: lo < 0 and mag <= -lo
      ok = lo < 0 && mag <= static_cast<std::uint64_t>(-(lo + 1)) + 1;
    } else if (ok) {
      ok = mag <= hi && (lo <= 0 || mag >= static_cast<std::uint64_t>(lo));
    }
    if (!ok) return shown(s) + " is not an integer in " + range;
    s = (negative && mag != 0 ? "-" : "") + std::to_string(mag);  // decimal, no leading zeros
    return {};
  };
  return CLI::Validator(check, range, kNumberValidator);
}

CLI::Validator one_of(std::initializer_list<int> values) {
  const std::vector<int> allowed(values);
  std::string list;
  for (int v : allowed) list += (list.empty() ? "" : "|") + std::to_string(v);
  auto check = [allowed, list](std::string& s) -> std::string {
    bool negative = false;
    std::uint64_t mag = 0;
    if (parse_decimal(s, &negative, &mag) && !negative)
      for (int v : allowed)
        if (v >= 0 && mag == static_cast<std::uint64_t>(v)) {
          s = std::to_string(v);
          return {};
        }
    return shown(s) + " is not one of " + list;
  };
  return CLI::Validator(check, list, kNumberValidator);
}

CLI::Validator real(double lo, double hi, Open open) {
  const bool open_lo = open == Open::Low || open == Open::Both;
  const bool open_hi = open == Open::High || open == Open::Both;
  const std::string range = std::string(open_lo ? "(" : "[") + number_text(lo) + ", " +
                            number_text(hi) + (open_hi ? ")" : "]");
  auto check = [lo, hi, open_lo, open_hi, range](std::string& s) -> std::string {
    const char* begin = s.c_str();
    char* end = nullptr;
    const bool starts_well =
        !s.empty() && !std::isspace(static_cast<unsigned char>(s[0]));  // strtod skips spaces
    const double x = starts_well ? std::strtod(begin, &end) : 0.0;
    const bool ok = starts_well && end == begin + s.size() && std::isfinite(x) &&
                    (open_lo ? x > lo : x >= lo) && (open_hi ? x < hi : x <= hi);
    if (!ok) return shown(s) + " is not a finite number in " + range;
    return {};
  };
  return CLI::Validator(check, range, kNumberValidator);
}

CLI::Validator non_empty() {
  auto check = [](std::string& s) -> std::string {
    return s.empty() ? std::string("an empty value names no file or directory") : std::string();
  };
  // no description: the help keeps showing TEXT
  return CLI::Validator(check, "", "loadkit-text");
}

void check_every_number(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    const std::string base = type.substr(0, type.find(':'));
    if (base != "UINT" && base != "INT" && base != "FLOAT") continue;
    try {
      // has its own range; check() made it non-modifying, and it must rewrite "010" as 10
      opt->get_validator(kNumberValidator)->non_modifying(false);
      continue;
    } catch (const CLI::OptionNotFound&) {
    }
    if (base == "UINT")
      opt->transform(integer(0, std::numeric_limits<std::uint64_t>::max()));
    else if (base == "INT")
      opt->transform(integer(std::numeric_limits<std::int64_t>::min(),
                             static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())));
    else
      opt->transform(real(-FLT_MAX, FLT_MAX));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    check_every_number(*sub);
}

}  // namespace cli
