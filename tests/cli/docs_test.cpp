// The documentation's code is real: every block marked
// `<!-- snippet: PATH -->` in README.md and docs/*.md is the file PATH,
// byte for byte, and the model format's numpy reader
// (tests/python/read_model.py) reads a committed model to the values the
// C++ library computes (skipped without python3 and numpy).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "innik/model/model.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = INNIK_SOURCE_DIR;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// path -> the fenced code block after `<!-- snippet: path -->` in a page.
std::map<std::string, std::string> snippets_of(const std::string& page) {
  std::map<std::string, std::string> found;
  const std::string marker = "<!-- snippet: ";
  for (std::size_t at = page.find(marker); at != std::string::npos;
       at = page.find(marker, at + 1)) {
    const std::size_t name_end = page.find(" -->", at);
    const std::string path = page.substr(at + marker.size(), name_end - at - marker.size());
    const std::size_t fence = page.find("```", name_end);
    const std::size_t body = page.find('\n', fence) + 1;
    const std::size_t close = page.find("\n```", body - 1);
    found[path] = page.substr(body, close + 1 - body);
  }
  return found;
}

TEST(DocsTest, MarkedSnippetsAreTheFilesTheyName) {
  std::vector<fs::path> pages = {kSource / "README.md"};
  for (const auto& e : fs::directory_iterator(kSource / "docs")) {
    if (e.path().extension() == ".md") pages.push_back(e.path());
  }
  std::map<std::string, std::string> all;
  for (const fs::path& page : pages) {
    for (const auto& [path, code] : snippets_of(read_file(page))) {
      SCOPED_TRACE(page.string() + ": snippet " + path);
      ASSERT_TRUE(fs::exists(kSource / path));
      EXPECT_EQ(code, read_file(kSource / path));
      all[path] = code;
    }
  }
  // The pages that promise checked code keep their markers.
  for (const char* path : {"tests/python/read_model.py", "apps/examples/solve_example.cpp",
                           "apps/examples/train_example.cpp"}) {
    EXPECT_EQ(all.count(path), 1u) << path << " is no longer shown in the docs";
  }
}

TEST(DocsTest, MarkerParsingFindsTheBlockAfterTheMarker) {
  const auto s =
      snippets_of("text\n<!-- snippet: a.py -->\n```python\nprint(1)\n\nx = 2\n```\nafter\n");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s.at("a.py"), "print(1)\n\nx = 2\n");
}

// A python3 that has numpy: the one on PATH, else Debian's.
std::string python_with_numpy() {
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(py) + " -c 'import numpy' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return py;
  }
  return "";
}

// "key v1 v2 ..." lines of the reader's output.
std::map<std::string, std::vector<std::string>> parse_lines(const std::string& text) {
  std::map<std::string, std::vector<std::string>> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream words(line);
    std::string key, word;
    words >> key;
    while (words >> word) lines[key].push_back(word);
  }
  return lines;
}

TEST(DocsTest, NumpyReaderMatchesTheLibrary) {
  const std::string python = python_with_numpy();
  if (python.empty()) GTEST_SKIP() << "no python3 with numpy";
  for (const char* name : {"planar4-expost.innik", "planar5-expost.innik"}) {
    SCOPED_TRACE(name);
    const fs::path model_path = kSource / "models" / name;
    const innik::IkModel model = innik::load_model(model_path.string());
    const int n = model.dof();
    Eigen::VectorXd theta(n);
    for (int i = 0; i < n; ++i) theta[i] = 0.15 * (i + 1) * (i % 2 ? -1 : 1);
    std::string cmd = python + " '" + (kSource / "tests/python/read_model.py").string() + "' '" +
                      model_path.string() + "'";
    char buf[64];
    for (int i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, " %.17g", theta[i]);
      cmd += buf;
    }
    FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    while (std::fgets(buf, sizeof buf, pipe)) out += buf;
    ASSERT_EQ(WEXITSTATUS(::pclose(pipe)), 0) << out;
    const auto lines = parse_lines(out);

    ASSERT_EQ(lines.count("robot"), 1u) << out;
    EXPECT_EQ(lines.at("robot").at(0), model.robot().id());
    EXPECT_EQ(lines.at("density").at(0), innik::density_kind_name(model.density().kind()));
    // Two tensors per dense layer, 2 subnets per block, the permutations
    // between blocks, 4 of the prior and 2 of the Gaussian.
    const auto& c = model.inn().config();
    EXPECT_EQ(std::stoi(lines.at("tensors").at(0)),
              c.blocks * 2 * (c.hidden_layers + 1) * 2 + (c.blocks - 1) + 4 + 2);
    // The density's mean is stored in double: read back exactly.
    const auto& mean = dynamic_cast<const innik::Gaussian&>(model.density()).mean();
    ASSERT_EQ(lines.at("density.mean").size(), static_cast<std::size_t>(mean.size()));
    for (int i = 0; i < mean.size(); ++i) {
      EXPECT_EQ(std::stod(lines.at("density.mean")[i]), mean[i]);
    }
    // numpy's float64 forward pass from the stored float weights against the
    // library's double network built from the same weights: the same sums
    // in another order.
    const innik::Inn<double> inn = model.inn().cast<double>();
    innik::Inn<double>::Workspace ws;
    innik::RowMat<double> in(1, n), g(1, n);
    in.row(0) = theta.transpose();
    inn.forward(in, g, ws);
    ASSERT_EQ(lines.at("g(theta)").size(), static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(std::stod(lines.at("g(theta)")[i]), g(0, i), 1e-12) << "output " << i;
    }
    // And the pose part is the arm's forward kinematics, to the INN's fit.
    const Eigen::VectorXd pose = model.robot().forward(theta);
    EXPECT_NEAR(g(0, 0), pose[0], 0.05);
    EXPECT_NEAR(g(0, 1), pose[1], 0.05);
  }
}

// The reader's conditional part (docs/conditional.md) against the library:
// θ = g⁻¹(0; c(f(θ₀))) of the committed conditional model, numpy's float64
// from the stored float weights against the library's double network.
TEST(DocsTest, NumpyReaderRunsTheConditionalNetwork) {
  const std::string python = python_with_numpy();
  if (python.empty()) GTEST_SKIP() << "no python3 with numpy";
  const fs::path model_path = kSource / "models" / "planar4-conditional.innik";
  const innik::IkModel model = innik::load_model(model_path.string());
  ASSERT_TRUE(model.conditional() != nullptr);
  const std::string cmd = python + " '" + (kSource / "tests/python/read_model.py").string() +
                          "' '" + model_path.string() + "' 0.3 -0.4 0.5 -0.6";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  ASSERT_EQ(WEXITSTATUS(::pclose(pipe)), 0) << out;
  const auto lines = parse_lines(out);
  ASSERT_EQ(lines.count("conditional_seed"), 1u) << out;
  const innik::ConditionalInn<double> net = model.conditional()->cast<double>();
  const Eigen::VectorXd pose = model.robot().forward(Eigen::Vector4d(0.3, -0.4, 0.5, -0.6));
  innik::RowMat<double> cond(1, net.cond_dim()), z = innik::RowMat<double>::Zero(1, net.dim());
  innik::RowMat<double> theta(1, net.dim());
  cond.setZero();
  for (int i = 0; i < 2; ++i) cond(0, i) = (pose[i] - net.cond_mean()[i]) / net.cond_std()[i];
  innik::ConditionalInn<double>::Workspace ws;
  net.inverse(z, cond, theta, ws);
  ASSERT_EQ(lines.at("conditional_seed").size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::stod(lines.at("conditional_seed")[i]), theta(0, i), 1e-12) << "joint " << i;
  }
  // The network's mode for that pose lands near it: a trained model.
  EXPECT_LT(std::stod(lines.at("conditional_seed_error").at(0)), 0.05);
}

}  // namespace
