#include "core/json_text.hpp"

#include <nlohmann/json.hpp>

namespace innik::detail {
namespace {

using json = nlohmann::json;

class DepthChecker : public nlohmann::json_sax<json> {
 public:
  explicit DepthChecker(std::size_t max_depth) : max_depth_(max_depth) {}
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return enter(); }
  bool key(string_t&) override { return true; }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override { return enter(); }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception&) override {
    problem_ = "syntax error at byte " + std::to_string(position);
    return false;
  }
  const std::string& problem() const { return problem_; }

 private:
  bool enter() {
    if (++depth_ > max_depth_) {
      problem_ = "nested more than " + std::to_string(max_depth_) + " levels deep";
      return false;
    }
    return true;
  }
  bool leave() {
    --depth_;
    return true;
  }

  std::size_t max_depth_, depth_ = 0;
  std::string problem_;
};

}  // namespace

std::string quote(const std::string& text) {
  return json(text).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += shape[i] == -1 ? std::string("any") : std::to_string(shape[i]);
  }
  return out + "]";
}

std::string json_problem(std::string_view text, std::size_t max_depth) {
  DepthChecker checker(max_depth);
  if (!json::sax_parse(text.begin(), text.end(), &checker)) {
    return checker.problem().empty() ? std::string("not valid JSON") : checker.problem();
  }
  return "";
}

}  // namespace innik::detail
