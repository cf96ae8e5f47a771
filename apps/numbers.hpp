// One strict parser for every number the CLI takes: the whole text is the
// number, in the range of its type, finite; no wrap of "-1" into an unsigned
// seed, no saturation of 2^64 to 2^64 - 1, no "nan" meaning "the default".
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace innik::cli {

// Each throws std::invalid_argument naming `option` and the text.
std::uint64_t parse_unsigned(const std::string& option, const std::string& text);
std::int64_t parse_integer(const std::string& option, const std::string& text);
double parse_finite(const std::string& option, const std::string& text);

// Attaches the strict check of its type (UINT, INT, FLOAT) to every option
// of `app` and of its subcommands, before CLI11 converts the text: one rule
// for every number, and none forgotten when an option is added.
void check_numbers_strictly(CLI::App& app);

}  // namespace innik::cli
