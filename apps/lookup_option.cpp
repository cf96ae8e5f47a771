#include "lookup_option.hpp"

#include <cstdio>

namespace innik::cli {

std::vector<CLI::Option*> add_lookup_options(CLI::App* cmd, PoseTableOptions* options) {
  auto* rows =
      cmd->add_option("--lookup-rows", options->rows,
                      "lookup: configurations in the pose-feature table (uniform within limits)")
          ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 31));
  auto* length =
      cmd->add_option("--lookup-length", options->length,
                      "lookup: metres that weigh as one unit of rotation column (default: the "
                      "robot's reach)")
          ->check(CLI::PositiveNumber);
  auto* starts = cmd->add_option("--lookup-starts-per-k", options->starts_per_k,
                                 "lookup: nearest rows tried first, per solution wanted")
                     ->check(CLI::PositiveNumber);
  return {rows, length, starts};
}

std::string lookup_memory_line(const LocalIk& local) {
  const PoseTable* table = lookup_table(local);
  if (!table) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "lookup table: %lld rows, %.2f MB (joints, features and k-d tree), length %.3g m",
                static_cast<long long>(table->size()), table->memory_bytes() / 1e6,
                table->length());
  return buf;
}

}  // namespace innik::cli
