// innik plot: runs the CLI on a committed model for each kind of picture,
// checks the SVG is well formed and holds what it should (one polyline per
// arm, one marker per latent), that rsvg-convert renders it when present,
// and that bad input is one line on stderr and exit status 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kCli = INNIK_CLI;
const std::string kModels = std::string(INNIK_SOURCE_DIR) + "/models/";

struct CliRun {
  int status = -1;
  std::string err;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("innik_plot_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `innik ARGS`, stdout discarded, stderr kept.
  CliRun innik(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = "'" + kCli + "' " + args + " >/dev/null 2>'" + err.string() + "'";
    const int raw = std::system(cmd.c_str());
    CliRun r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.err = read_file(err);
    return r;
  }

  fs::path dir_;
};

// A strict enough check of our own XML: every tag closed in order, one
// root <svg>, attribute values quoted, only the five XML entities.
::testing::AssertionResult well_formed_svg(const std::string& s) {
  std::vector<std::string> open;
  int roots = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '&') {
      const std::size_t end = s.find(';', i);
      const std::string entity = end == std::string::npos ? "" : s.substr(i, end - i + 1);
      if (entity != "&amp;" && entity != "&lt;" && entity != "&gt;" && entity != "&quot;" &&
          entity != "&apos;") {
        return ::testing::AssertionFailure() << "bad entity at " << i;
      }
      continue;
    }
    if (s[i] == '>') return ::testing::AssertionFailure() << "stray '>' at " << i;
    if (s[i] != '<') continue;
    if (s.compare(i, 2, "<?") == 0) {
      const std::size_t end = s.find("?>", i);
      if (end == std::string::npos) return ::testing::AssertionFailure() << "unclosed <?";
      i = end + 1;
      continue;
    }
    const bool closing = i + 1 < s.size() && s[i + 1] == '/';
    std::size_t j = i + (closing ? 2 : 1);
    std::string name;
    while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-')) {
      name += s[j++];
    }
    if (name.empty()) return ::testing::AssertionFailure() << "tag without a name at " << i;
    bool in_quote = false, self_closing = false;
    for (; j < s.size(); ++j) {
      if (s[j] == '"') in_quote = !in_quote;
      if (in_quote) {
        if (s[j] == '<') return ::testing::AssertionFailure() << "'<' in an attribute at " << j;
        continue;
      }
      if (s[j] == '>') break;
    }
    if (j >= s.size()) return ::testing::AssertionFailure() << "unterminated <" << name;
    self_closing = s[j - 1] == '/';
    if (closing) {
      if (open.empty() || open.back() != name) {
        return ::testing::AssertionFailure()
               << "</" << name << "> closes " << (open.empty() ? "nothing" : open.back());
      }
      open.pop_back();
    } else if (!self_closing) {
      if (open.empty()) {
        ++roots;
        if (name != "svg") return ::testing::AssertionFailure() << "root is <" << name << ">";
      }
      open.push_back(name);
    } else if (open.empty()) {
      return ::testing::AssertionFailure() << "<" << name << "/> outside the root";
    }
    i = j;
  }
  if (!open.empty()) return ::testing::AssertionFailure() << "<" << open.back() << "> unclosed";
  if (roots != 1) return ::testing::AssertionFailure() << roots << " root elements";
  return ::testing::AssertionSuccess();
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// The values of attribute attr in the elements of class css_class that have
// it.
std::vector<std::string> attributes(const std::string& svg, const std::string& css_class,
                                    const std::string& attr) {
  std::vector<std::string> values;
  const std::string mark = "class=\"" + css_class + "\"";
  for (std::size_t at = svg.find(mark); at != std::string::npos; at = svg.find(mark, at + 1)) {
    const std::size_t begin = svg.rfind('<', at), end = svg.find('>', at);
    const std::string element = svg.substr(begin, end - begin);
    const std::size_t found = element.find(" " + attr + "=\"");
    if (found == std::string::npos) continue;  // an element of the class without it
    const std::size_t a = found + attr.size() + 3;
    values.push_back(element.substr(a, element.find('"', a) - a));
  }
  return values;
}

bool have_rsvg() { return std::system("command -v rsvg-convert >/dev/null 2>&1") == 0; }

// Renders svg to PNG with rsvg-convert; the PNG must exist and be non-empty.
void expect_renders(const fs::path& svg) {
  const fs::path png = fs::path(svg).replace_extension(".png");
  const std::string cmd =
      "rsvg-convert -o '" + png.string() + "' '" + svg.string() + "' 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(fs::exists(png));
  const std::string bytes = read_file(png);
  ASSERT_GT(bytes.size(), 1000u);  // a blank 1000x500 PNG alone is smaller than a plot
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

TEST(SvgCheck, RejectsBrokenDocuments) {
  EXPECT_TRUE(well_formed_svg(
      "<?xml version=\"1.0\"?>\n<svg a=\"1\"><g><line/></g><text>a &amp; b</text></svg>\n"));
  EXPECT_FALSE(well_formed_svg("<svg><g></svg>"));                 // unclosed group
  EXPECT_FALSE(well_formed_svg("<svg><line/>"));                   // unclosed root
  EXPECT_FALSE(well_formed_svg("<svg></svg><svg></svg>"));         // two roots
  EXPECT_FALSE(well_formed_svg("<svg><text>a & b</text></svg>"));  // bare ampersand
  EXPECT_FALSE(well_formed_svg("<svg><text>a > b</text></svg>"));  // bare '>'
  EXPECT_FALSE(well_formed_svg("<svg a=\"<\"></svg>"));            // '<' in an attribute
  EXPECT_FALSE(well_formed_svg("<html></html>"));                  // not SVG
}

TEST_F(PlotTest, SolutionsDrawsEveryArmTwiceSeedAndRefined) {
  const fs::path out = dir_ / "solutions.svg";
  const CliRun r = innik("plot solutions --model " + kModels +
                         "planar4-expost.innik --pose 1.5,0.8 -k 7 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_TRUE(well_formed_svg(svg));
  // Polylines: one per arm and one workspace circle per panel.
  EXPECT_EQ(count(svg, "<polyline points=\""), 2 * 7 + 2);
  EXPECT_EQ(count(svg, "class=\"arm seed\""), 7);
  EXPECT_EQ(count(svg, "class=\"arm refined\""), 7);
  EXPECT_NE(svg.find("7/7 converged"), std::string::npos);
  // Every refined arm ends on the target (the right panel's ring), to the
  // file's 0.01 px.
  const auto cx = attributes(svg, "target", "cx"), cy = attributes(svg, "target", "cy");
  ASSERT_EQ(cx.size(), 2u);
  for (const std::string& points : attributes(svg, "arm refined", "points")) {
    const std::string last = points.substr(points.rfind(' ') + 1);
    const std::size_t comma = last.find(',');
    EXPECT_NEAR(std::stod(last.substr(0, comma)), std::stod(cx[1]), 0.011) << points;
    EXPECT_NEAR(std::stod(last.substr(comma + 1)), std::stod(cy[1]), 0.011) << points;
  }
  // The unrefined seeds do miss it (RMSE ~0.02 length units, a pixel or two).
  double worst_miss = 0;
  for (const std::string& points : attributes(svg, "arm seed", "points")) {
    const std::string last = points.substr(points.rfind(' ') + 1);
    const std::size_t comma = last.find(',');
    const double dx = std::stod(last.substr(0, comma)) - std::stod(cx[0]);
    const double dy = std::stod(last.substr(comma + 1)) - std::stod(cy[0]);
    worst_miss = std::max(worst_miss, std::hypot(dx, dy));
  }
  EXPECT_GT(worst_miss, 0.5);
  EXPECT_NE(svg.find("target (1.5, 0.8)"), std::string::npos);
  // No temporary file left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().extension() == ".svg";
  EXPECT_EQ(files, 1);
  if (have_rsvg()) expect_renders(out);
}

// The points "x,y x,y ..." of a polyline attribute.
std::vector<std::pair<double, double>> vertices(const std::string& points) {
  std::vector<std::pair<double, double>> out;
  std::stringstream in(points);
  std::string pair;
  while (in >> pair) {
    const std::size_t comma = pair.find(',');
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

// A spatial arm (Panda, 7 joints): k arms in each of two views, each a
// polyline through base, 7 joint origins and tip (9 vertices); every tip on
// the target ring; the views share their x axis 500 px apart; the target
// frame's axes point as its quaternion says, at the scale of the views.
TEST_F(PlotTest, SpatialSolutionsDrawTwoViewsOfEveryArmAndTheTargetFrame) {
  const fs::path out = dir_ / "panda.svg";
  // Target (0.4, 0.2, 0.5) m, q = (0, 1, 0, 0): R = diag(1, -1, -1).
  const CliRun r =
      innik("plot solutions --robot " + std::string(INNIK_SOURCE_DIR) +
            "/robots/panda.urdf --pose 0.4,0.2,0.5,0,1,0,0 -k 3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_TRUE(well_formed_svg(svg));
  EXPECT_NE(svg.find("3 of 3 solutions"), std::string::npos);
  EXPECT_NE(svg.find("front view (x-z)"), std::string::npos);
  EXPECT_NE(svg.find("top view (x-y)"), std::string::npos);
  const auto arms = attributes(svg, "arm", "points");
  ASSERT_EQ(arms.size(), 6u);  // 3 arms × 2 views, front first
  const auto cx = attributes(svg, "target", "cx"), cy = attributes(svg, "target", "cy");
  ASSERT_EQ(cx.size(), 2u);  // one ring per view
  std::vector<std::vector<std::pair<double, double>>> v;
  for (const std::string& a : arms) v.push_back(vertices(a));
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_EQ(v[i].size(), 9u) << arms[i];
    const std::size_t view = i / 3;
    EXPECT_EQ(v[i].front(), v[3 * view].front()) << "every arm starts at the base";
    EXPECT_NEAR(v[i].back().first, std::stod(cx[view]), 0.011) << arms[i];
    EXPECT_NEAR(v[i].back().second, std::stod(cy[view]), 0.011) << arms[i];
  }
  for (std::size_t i = 0; i < 3; ++i) {  // the same x in both views
    for (std::size_t c = 0; c < 9; ++c) EXPECT_NEAR(v[i + 3][c].first - v[i][c].first, 500, 0.011);
  }
  // The frame: three axis polylines per view from the ring, x red, y green,
  // z blue, 0.1 m long. x = +x in both views gives the scale in px per m.
  std::vector<std::vector<std::pair<double, double>>> axis;
  for (const std::string& a : attributes(svg, "target", "points")) {
    axis.push_back(vertices(a));
  }
  ASSERT_EQ(axis.size(), 6u);
  const double scale = (axis[0][1].first - axis[0][0].first) / 0.1;
  ASSERT_GT(scale, 100);
  for (std::size_t i = 0; i < 6; ++i) {  // each from its view's ring
    ASSERT_EQ(axis[i].size(), 2u);
    EXPECT_EQ(axis[i][0].first, std::stod(cx[i / 3]));
    EXPECT_EQ(axis[i][0].second, std::stod(cy[i / 3]));
  }
  const double base_x = v[0].front().first, base_y = v[0].front().second;
  EXPECT_NEAR(std::stod(cx[0]) - base_x, 0.4 * scale, 0.02);  // x = 0.4
  EXPECT_NEAR(base_y - std::stod(cy[0]), 0.5 * scale, 0.02);  // front: z = 0.5 up
  EXPECT_NEAR(base_y - std::stod(cy[1]), 0.2 * scale, 0.02);  // top: y = 0.2 up
  // Front view: y axis (0, -1, 0) has no x–z extent, z axis (0, 0, -1)
  // points down the page; top view: y axis points down, z none.
  EXPECT_NEAR(axis[1][1].second - axis[1][0].second, 0, 0.011);
  EXPECT_NEAR(axis[2][1].second - axis[2][0].second, 0.1 * scale, 0.02);
  EXPECT_NEAR(axis[3][1].first - axis[3][0].first, 0.1 * scale, 0.02);
  EXPECT_NEAR(axis[4][1].second - axis[4][0].second, 0.1 * scale, 0.02);
  EXPECT_NEAR(axis[5][1].second - axis[5][0].second, 0, 0.011);
  if (have_rsvg()) expect_renders(out);
}

TEST_F(PlotTest, TrainingOverlaysModelsWithLabels) {
  const fs::path out = dir_ / "training.svg";
  const CliRun r =
      innik("plot training --model " + kModels + "planar4-expost.innik --model " + kModels +
            "planar4-expost-literal.innik --label fixed --label literal "
            "--x seconds --log-y --out " +
            out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_TRUE(well_formed_svg(svg));
  // Per model: training and validation loss, validation RMSE.
  EXPECT_EQ(count(svg, "class=\"curve\""), 6);
  EXPECT_NE(svg.find(">fixed</text>"), std::string::npos);
  EXPECT_NE(svg.find(">literal</text>"), std::string::npos);
  EXPECT_NE(svg.find("wall time (s)"), std::string::npos);
  if (have_rsvg()) expect_renders(out);
}

TEST_F(PlotTest, TrainingPerEpochHasAPointPerHistoryEntry) {
  const fs::path out = dir_ / "epochs.svg";
  const CliRun r =
      innik("plot training --model " + kModels + "planar4-expost.innik --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_TRUE(well_formed_svg(svg));
  // 5 epochs: a validation loss and a validation RMSE point for each, and
  // the validation loss before the first step (epoch 0, in the summary of
  // models trained since it was recorded; the committed ones are).
  EXPECT_EQ(count(svg, "class=\"point\""), 11);
  EXPECT_EQ(count(svg, "class=\"curve\""), 3);
  EXPECT_NE(svg.find(">epoch</text>"), std::string::npos);
  EXPECT_NE(svg.find(">planar4-expost</text>"), std::string::npos);  // default label
}

TEST_F(PlotTest, LatentsShowsTrainingLatentsEllipsesAndSeeds) {
  const fs::path out = dir_ / "latents.svg";
  const CliRun r =
      innik("plot latents --model " + kModels +
            "planar4-expost.innik --fit-samples 20000 --points 300 -k 40 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_TRUE(well_formed_svg(svg));
  EXPECT_EQ(count(svg, "class=\"latent\""), 300);
  EXPECT_EQ(count(svg, "class=\"ellipse\""), 4);  // 1σ and 2σ, marginal and conditional
  // Every seed is drawn (those outside the range are clipped, not dropped).
  EXPECT_EQ(count(svg, "class=\"seed-marginal\""), 40);
  EXPECT_EQ(count(svg, "class=\"seed-conditional\""), 40);
  EXPECT_EQ(svg.find("first two of"), std::string::npos);  // 4 DOF: exactly 2 latents
  if (have_rsvg()) expect_renders(out);
}

TEST_F(PlotTest, LatentsOfSixJointsSaysItShowsTheFirstTwoDimensions) {
  const fs::path out = dir_ / "latents6.svg";
  const CliRun r =
      innik("plot latents --model " + kModels +
            "planar6-expost.innik --fit-samples 5000 --points 100 -k 10 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(read_file(out).find("first two of 4 latent dimensions"), std::string::npos);
}

TEST_F(PlotTest, BadInputIsOneLineAndExitStatus2) {
  const std::string model = kModels + "planar4-expost.innik";
  const std::string out = (dir_ / "bad.svg").string();
  const std::vector<std::string> cases = {
      "plot histogram --model " + model + " --out " + out,
      "plot solutions --model " + (dir_ / "missing.innik").string() + " --pose 1,1 --out " + out,
      "plot solutions --model " + model + " --pose 1,x --out " + out,
      "plot solutions --model " + model + " --pose 1 --out " + out,
      "plot solutions --model " + model + " --pose 1,1 -k 0 --out " + out,
      "plot solutions --model " + model + " --pose 1,1 --out " +
          (dir_ / "no/such/dir.svg").string(),
      "plot latents --model " + model + " --near -1 --out " + out,
      "plot training --model " + model + " --label a --label b --out " + out,
      "plot training --model " + model + " --x minutes --out " + out,
      "plot latents --model " + model + " -k 0 --out " + out,
      "plot latents --model " + model + " --pose 1,2,3 --out " + out,
      "plot",
      "plot solutions --model " + model + " --pose 1,1 --bogus --out " + out,
  };
  for (const std::string& args : cases) {
    const CliRun r = innik(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count(r.err, "\n"), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  EXPECT_NE(innik(cases[0]).err.find("unknown kind 'histogram' (expected solutions, training or "
                                     "latents)"),
            std::string::npos);
  EXPECT_NE(innik(cases[4]).err.find("-k: '0' is not >= 1 and <= 100000"), std::string::npos);
}

}  // namespace
