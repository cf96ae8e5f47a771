#include "numbers.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "innik/solve/solutions.hpp"

namespace innik::cli {
namespace {

std::invalid_argument refuse(const std::string& option, const std::string& text,
                             const std::string& expected) {
  return std::invalid_argument(option + ": '" + text + "' is not " + expected);
}

template <typename T>
T parse_whole(const std::string& option, const std::string& text, const std::string& expected) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec == std::errc::result_out_of_range)
    throw refuse(option, text, expected + " (out of range)");
  if (ec != std::errc() || ptr != end || text.empty()) throw refuse(option, text, expected);
  return value;
}

// Reports a parser's complaint without the option (CLI11 prefixes it).
std::string complaint(const std::invalid_argument& e, const std::string& option) {
  const std::string what = e.what();
  return what.rfind(option + ": ", 0) == 0 ? what.substr(option.size() + 2) : what;
}

CLI::Validator strict(const std::string& type) {
  return CLI::Validator(
      [type](std::string& text) -> std::string {
        try {
          if (type == "UINT") parse_unsigned("", text);
          if (type == "INT") parse_integer("", text);
          if (type == "FLOAT") parse_finite("", text);
        } catch (const std::invalid_argument& e) {
          return complaint(e, "");
        }
        return "";
      },
      "", "strict-" + type);
}

// Ranges that hold for an option in every command that has it
// (docs/user-guide.md): times get an upper bound so that no wait is endless
// ("--time-cap-ms 1e300" ran forever), temperatures one within float range.
struct OptionRange {
  const char* option;
  double low, high;  // closed; low_open: low itself is refused
  bool low_open;
};
constexpr OptionRange kRanges[] = {
    {"--time-cap-ms", 0, 3'600'000, true},      // one hour per pose
    {"--timeout-ms", 0, 3'600'000, true},       // one hour per solve
    {"--max-seconds", 0, 2'592'000, false},     // 30 days of training
    {"--checkpoint-minutes", 0, 43'200, true},  // 30 days
    {"--temperature", 0, 100, true},            // z ~ N(0, t^2 I), float
    // Solutions per pose in every command (kMaxSolutions of solutions.hpp;
    // compare's metrics take at most kMaxMetricSolutions on top).
    {"-k", 1, kMaxSolutions, false},
};

std::string range_text(const OptionRange& r) {
  std::ostringstream text;
  text << (r.low_open ? "> " : ">= ") << r.low << " and <= " << r.high;
  return text.str();
}

CLI::Validator in_range(const OptionRange& r) {
  return CLI::Validator(
      [r](std::string& text) -> std::string {
        double v = 0;
        try {
          v = parse_finite("", text);
        } catch (const std::invalid_argument& e) {
          return complaint(e, "");
        }
        const bool low_ok = r.low_open ? v > r.low : v >= r.low;
        if (low_ok && v <= r.high) return "";
        return "'" + text + "' is not " + range_text(r);
      },
      "", std::string("range") + r.option);
}

void attach(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    std::string type = option->get_type_name();
    type = type.substr(0, type.find(':'));
    if (type == "UINT" || type == "INT" || type == "FLOAT") option->check(strict(type));
    for (const OptionRange& r : kRanges) {
      if (option->check_name(r.option)) option->check(in_range(r));
    }
  }
  for (CLI::App* sub : app.get_subcommands({})) attach(*sub);
}

}  // namespace

std::uint64_t parse_unsigned(const std::string& option, const std::string& text) {
  return parse_whole<std::uint64_t>(option, text,
                                    "an integer in 0 .. 18446744073709551615 (2^64 - 1)");
}

std::int64_t parse_integer(const std::string& option, const std::string& text) {
  return parse_whole<std::int64_t>(option, text, "an integer");
}

double parse_finite(const std::string& option, const std::string& text) {
  // strtod, not from_chars: it also reads hexadecimal floats and "inf",
  // which is then refused by name.
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) {
    throw refuse(option, text, "a number");
  }
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) throw refuse(option, text, "a number");
  if (!std::isfinite(value) || (errno == ERANGE && std::abs(value) > 1)) {
    throw refuse(option, text, "a finite number");
  }
  return value;
}

void check_numbers_strictly(CLI::App& app) { attach(app); }

}  // namespace innik::cli
