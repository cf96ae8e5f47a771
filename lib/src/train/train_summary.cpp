// TrainSummary: its one-line report and its JSON text.
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "innik/train/train.hpp"
#include "train/epoch_report_json.hpp"

namespace innik {

std::string TrainSummary::brief_report() const {
  std::ostringstream out;
  out << train_termination_name(termination) << " after "
      << (history.empty() ? 0 : history.back().epoch) << " epochs, " << steps << " steps, "
      << samples_seen << " samples, " << seconds << " s";
  if (!history.empty()) {
    out << "; val loss " << history.back().val_loss << ", val RMSE " << history.back().val_rmse;
  }
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

std::string to_json(const TrainSummary& s) {
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& r : s.history) hist.push_back(detail::report_json(r));
  nlohmann::json j = {{"history", hist},
                      {"termination", train_termination_name(s.termination)},
                      {"message", s.message},
                      {"seconds", s.seconds},
                      {"samples_seen", s.samples_seen},
                      {"steps", s.steps},
                      {"initial_val_loss", s.initial_val_loss}};
  return j.dump();
}

}  // namespace innik
