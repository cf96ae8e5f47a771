// load_urdf: the shipped robots against their published DH tables (written
// out by hand here), chain selection, fixed-joint folding, and every refusal.
#include "innik/robot/urdf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "expect_invalid.hpp"

namespace innik {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string robot_path(const std::string& name) {
  return std::string(INNIK_SOURCE_DIR) + "/robots/" + name + ".urdf";
}

Eigen::Matrix4d rot_x(double a) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}
Eigen::Matrix4d rot_z(double a) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}
Eigen::Matrix4d trans(double x, double y, double z) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return T;
}

// Standard DH: T_i = rotZ(θ_i) transZ(d_i) transX(a_i) rotX(α_i).
Eigen::Matrix4d standard_dh(const Eigen::VectorXd& theta, const std::vector<double>& d,
                            const std::vector<double>& a, const std::vector<double>& alpha) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    T = T * rot_z(theta[i]) * trans(0, 0, d[i]) * trans(a[i], 0, 0) * rot_x(alpha[i]);
  }
  return T;
}

// Modified (Craig) DH: T_i = rotX(α_{i−1}) transX(a_{i−1}) rotZ(θ_i) transZ(d_i);
// the last row (θ = 0) is the flange.
Eigen::Matrix4d modified_dh(const Eigen::VectorXd& theta, const std::vector<double>& a,
                            const std::vector<double>& d, const std::vector<double>& alpha) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double q = static_cast<Eigen::Index>(i) < theta.size() ? theta[i] : 0.0;
    T = T * rot_x(alpha[i]) * trans(a[i], 0, 0) * rot_z(q) * trans(0, 0, d[i]);
  }
  return T;
}

double max_difference_over_random_configurations(
    const std::string& robot, const std::function<Eigen::Matrix4d(const Eigen::VectorXd&)>& dh) {
  const auto chain = load_urdf(robot_path(robot));
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::VectorXd theta(chain->dof());
    for (int j = 0; j < chain->dof(); ++j) {
      theta[j] = std::uniform_real_distribution<double>(chain->joints()[j].lower,
                                                        chain->joints()[j].upper)(rng);
    }
    worst = std::max(worst, (chain->tip_pose(theta).matrix() - dh(theta)).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(Urdf, PandaMatchesFrankasModifiedDhTable) {
  const double h = M_PI / 2;
  const std::vector<double> a = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const std::vector<double> d = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const std::vector<double> alpha = {0, -h, h, h, -h, h, h, 0};
  EXPECT_LT(max_difference_over_random_configurations(
                "panda", [&](const Eigen::VectorXd& t) { return modified_dh(t, a, d, alpha); }),
            1e-12);
  const auto chain = load_urdf(robot_path("panda"));
  EXPECT_EQ(chain->dof(), 7);
  EXPECT_DOUBLE_EQ(chain->lower_limits()[3], -3.0718);
  EXPECT_DOUBLE_EQ(chain->upper_limits()[5], 3.7525);
}

TEST(Urdf, Iiwa7MatchesItsDhTable) {
  const double h = M_PI / 2;
  const std::vector<double> d = {0.34, 0, 0.4, 0, 0.4, 0, 0.126};
  const std::vector<double> a(7, 0.0);
  const std::vector<double> alpha = {-h, h, h, -h, -h, h, 0};
  EXPECT_LT(max_difference_over_random_configurations(
                "iiwa7", [&](const Eigen::VectorXd& t) { return standard_dh(t, d, a, alpha); }),
            1e-12);
  const auto chain = load_urdf(robot_path("iiwa7"));
  EXPECT_NEAR(chain->upper_limits()[6], 175 * M_PI / 180, 1e-15);
  EXPECT_NEAR(chain->lower_limits()[1], -120 * M_PI / 180, 1e-15);
}

TEST(Urdf, Ur5MatchesUniversalRobotsDhTable) {
  const double h = M_PI / 2;
  const std::vector<double> d = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const std::vector<double> a = {0, -0.425, -0.39225, 0, 0, 0};
  const std::vector<double> alpha = {h, 0, 0, h, -h, 0};
  EXPECT_LT(max_difference_over_random_configurations(
                "ur5", [&](const Eigen::VectorXd& t) { return standard_dh(t, d, a, alpha); }),
            1e-12);
  EXPECT_DOUBLE_EQ(load_urdf(robot_path("ur5"))->upper_limits()[0], 2 * M_PI);
}

// A small tree: base -> a (revolute z) -> b (fixed) -> c (prismatic x) -> d,
// and a branch a -> e (revolute y).
std::string tree_urdf(const std::string& extra_joint_attributes = "",
                      const std::string& axis_a = "0 0 1",
                      const std::string& origin_c = "0.1 0 0.2") {
  return R"(<robot name="t">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="e"/>
  <joint name="ja" type="revolute" )" +
         extra_joint_attributes + R"(><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5"/><axis xyz=")" +
         axis_a + R"("/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
  <joint name="jb" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="jc" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz=")" +
         origin_c +
         R"("/><axis xyz="1 0 0"/><limit lower="0" upper="0.4" effort="0" velocity="0"/></joint>
  <joint name="je" type="continuous"><parent link="a"/><child link="e"/>
    <axis xyz="0 1 0"/></joint>
</robot>)";
}

TEST(Urdf, FixedJointsFoldIntoTheNextOriginAndTipIsChosen) {
  UrdfOptions options;
  options.tip = "c";
  const auto chain = parse_urdf(tree_urdf(), "tree.urdf", options);
  ASSERT_EQ(chain->dof(), 2);
  EXPECT_EQ(chain->joints()[1].type, SpatialJoint::Type::kPrismatic);
  const double theta[2] = {0.7, 0.25};
  // By hand: transZ(0.5) rotZ(0.7) transX(0.3) rotZ(π/2) trans(0.1, 0, 0.2)
  // then 0.25 along the (rotated) x axis.
  Eigen::Isometry3d T;
  chain->tip_pose(theta, &T, nullptr);
  const double c = 0.7 + M_PI / 2;
  const Eigen::Vector3d expected(0.3 * std::cos(0.7) + 0.35 * std::cos(c),
                                 0.3 * std::sin(0.7) + 0.35 * std::sin(c), 0.7);
  EXPECT_LT((T.translation() - expected).norm(), 1e-15);
  EXPECT_THAT(chain->id(), HasSubstr(",base,c]:full"));
  EXPECT_THAT(chain->id(), HasSubstr("urdf[" + urdf_content_hash(tree_urdf())));

  options.base = "a";
  options.tip = "e";
  const auto branch = parse_urdf(tree_urdf(), "tree.urdf", options);
  ASSERT_EQ(branch->dof(), 1);
  EXPECT_TRUE(std::isinf(branch->upper_limits()[0]));
  EXPECT_EQ(branch->joints()[0].axis, Eigen::Vector3d::UnitY());
}

TEST(Urdf, IdChangesWithTheFileContent) {
  UrdfOptions options;
  options.tip = "c";
  EXPECT_NE(parse_urdf(tree_urdf(), "x", options)->id(),
            parse_urdf(tree_urdf("", "0 0 1", "0.1 0 0.3"), "x", options)->id());
  EXPECT_NE(urdf_content_hash("a"), urdf_content_hash("b"));
  EXPECT_EQ(urdf_content_hash("").size(), 16u);
}

void expect_refused(const std::string& xml, const UrdfOptions& options,
                    const std::vector<std::string>& parts) {
  try {
    parse_urdf(xml, "bad.urdf", options);
    ADD_FAILURE() << "accepted; expected an error naming " << parts.front();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.urdf: "));
    for (const auto& part : parts) EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(Urdf, RefusesWhatItCannotRepresent) {
  UrdfOptions tip_c;
  tip_c.tip = "c";
  expect_refused(tree_urdf(), {}, {"link 'a'", "branches", "je"});
  expect_refused(tree_urdf(),
                 [] {
                   UrdfOptions o;
                   o.tip = "nowhere";
                   return o;
                 }(),
                 {"link 'nowhere'", "no such link"});
  expect_refused(tree_urdf(),
                 [] {
                   UrdfOptions o;
                   o.base = "nowhere";
                   return o;
                 }(),
                 {"link 'nowhere' (base)"});
  expect_refused(tree_urdf(),
                 [] {
                   UrdfOptions o;
                   o.base = "c";
                   o.tip = "a";
                   return o;
                 }(),
                 {"not below base link 'c'"});
  expect_refused(tree_urdf(),
                 [] {
                   UrdfOptions o;
                   o.base = "a";
                   o.tip = "b";
                   return o;
                 }(),
                 {"no movable joint"});
  expect_refused(tree_urdf("", "0 0 0"), tip_c, {"joint 'ja'", "axis", "zero"});
  expect_refused(tree_urdf("", "0 0 1", "nan 0 0"), tip_c, {"jc"});
  expect_refused("<robot name='x'><link name='a'/>", {}, {"not a valid URDF"});
  expect_refused("not xml at all", {}, {"not a valid URDF"});
  const std::string mimic = R"(<robot name="m"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
      <limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
      <limit lower="-1" upper="1" effort="0" velocity="0"/><mimic joint="j1"/></joint></robot>)";
  expect_refused(mimic, {}, {"joint 'j2'", "mimic"});
  for (const std::string type : {"floating", "planar"}) {
    const std::string xml = R"(<robot name="f"><link name="a"/><link name="b"/>
      <joint name="jf" type=")" +
                            type + R"("><parent link="a"/><child link="b"/></joint></robot>)";
    expect_refused(xml, {}, {"joint 'jf'", type});
  }
  const std::string swapped = R"(<robot name="s"><link name="a"/><link name="b"/>
    <joint name="js" type="revolute"><parent link="a"/><child link="b"/>
      <limit lower="1" upper="-1" effort="0" velocity="0"/></joint></robot>)";
  expect_refused(swapped, {}, {"joint 'js'", "lower 1 is above upper -1"});
  const std::string no_limit = R"(<robot name="s"><link name="a"/><link name="b"/>
    <joint name="jl" type="prismatic"><parent link="a"/><child link="b"/></joint></robot>)";
  expect_refused(no_limit, {}, {"not a valid URDF"});
}

TEST(Urdf, MissingFileNamesThePath) {
  innik::testing::expect_invalid([] { load_urdf("/nonexistent/robot.urdf"); },
                                 "/nonexistent/robot.urdf: cannot open: No such file or directory");
}

// Issue 26: what a hostile file can make of the parser and the numbers.
std::string nested(std::size_t depth) {
  std::string xml = "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\"/>";
  for (std::size_t i = 0; i < depth; ++i) xml += "<x>";
  for (std::size_t i = 0; i < depth; ++i) xml += "</x>";
  return xml + "</robot>";
}

TEST(Urdf, DeepNestingIsRefusedBeforeTheXmlParser) {
  // 40 000 levels crashed urdfdom's recursive parser (exit 139).
  for (std::size_t depth : {kMaxUrdfDepth, std::size_t{40000}, std::size_t{1000000}}) {
    expect_refused(nested(depth), {},
                   {"elements nest more than " + std::to_string(kMaxUrdfDepth) + " levels deep"});
  }
  // The robot element is one level: kMaxUrdfDepth - 1 <x> levels below it
  // reach the parser, which finds no movable joint in that robot.
  expect_refused(nested(kMaxUrdfDepth - 1), {}, {"no movable joint"});
}

TEST(Urdf, OriginsAndLimitsBeyondTheirRangeAreRefused) {
  UrdfOptions tip_c;
  tip_c.tip = "c";
  // 1e200 m gave a chain whose poses were inf and NaN, printed as null.
  expect_refused(tree_urdf("", "0 0 1", "1e200 0 0"), tip_c,
                 {"joint 'jc'", "<origin> must be finite with xyz within +-10000 m"});
  expect_refused(tree_urdf("", "0 0 1", "0 0 -10000.5"), tip_c, {"joint 'jc'", "<origin>"});
  EXPECT_EQ(parse_urdf(tree_urdf("", "0 0 1", "0 0 -10000"), "x", tip_c)->dof(), 2);
  expect_refused(tree_urdf("", "1e300 1e300 0"), tip_c, {"joint 'ja'", "<axis> is not finite"});
  const std::string far_limit = R"(<robot name="s"><link name="a"/><link name="b"/>
    <joint name="jl" type="prismatic"><parent link="a"/><child link="b"/>
      <limit lower="-1e200" upper="1" effort="0" velocity="0"/></joint></robot>)";
  expect_refused(far_limit, {}, {"joint 'jl'", "<limit> lower/upper must be finite and within"});
}

TEST(Urdf, NamesWithNewlinesOrBadUtf8GiveOneLineOfUtf8) {
  const std::string xml =
      "<robot name='n'><link name='a'/><link name='b'/>"
      "<joint name='j&#10;k\xff' type='revolute'><parent link='a'/>"
      "<child link='b'/><axis xyz='0 0 0'/>"
      "<limit lower='-1' upper='1' effort='0' velocity='0'/></joint></robot>";
  try {
    parse_urdf(xml, "bad\npath.urdf");
    ADD_FAILURE() << "accepted a zero axis";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_THAT(what, HasSubstr("bad\\npath.urdf: joint 'j"));
    EXPECT_THAT(what, HasSubstr("k\\xFF': <axis> is zero"));
  }
  UrdfOptions tip;
  tip.tip = "line\none";
  expect_refused(tree_urdf(), tip, {"link 'line\\none' (tip): no such link"});
}

TEST(Urdf, FilesThatAreNotRegularAreRefusedUnread) {
  innik::testing::expect_invalid([] { load_urdf("/dev/zero"); },
                                 "/dev/zero: is a character device, not a regular file");
  innik::testing::expect_invalid([] { load_urdf("/"); }, "/: is a directory, not a regular file");
  innik::testing::expect_invalid(
      [] { parse_urdf(std::string(kMaxUrdfBytes + 1, ' '), "big"); },
      "big: is 67108865 bytes, more than the 67108864 a URDF file may have");
}

TEST(Urdf, LongChainParsesWithoutRecursionTrouble) {
  // 20 000 fixed joints, then one revolute: depth in the link tree, not in
  // the XML, so the parse must stay linear and on the stack.
  std::string xml = "<robot name='long'><link name='l0'/>";
  const int n = 20000;
  for (int i = 1; i <= n + 1; ++i) xml += "<link name='l" + std::to_string(i) + "'/>";
  for (int i = 1; i <= n; ++i) {
    xml += "<joint name='f" + std::to_string(i) + "' type='fixed'><parent link='l" +
           std::to_string(i - 1) + "'/><child link='l" + std::to_string(i) +
           "'/><origin xyz='0.001 0 0'/></joint>";
  }
  xml += "<joint name='r' type='revolute'><parent link='l" + std::to_string(n) +
         "'/><child link='l" + std::to_string(n + 1) +
         "'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='0' velocity='0'/></joint>"
         "</robot>";
  const auto chain = parse_urdf(xml, "long.urdf");
  ASSERT_EQ(chain->dof(), 1);
  Eigen::Isometry3d T;
  const double theta = 0;
  chain->tip_pose(&theta, &T, nullptr);
  EXPECT_NEAR(T.translation().x(), 20.0, 1e-9);
}

}  // namespace
}  // namespace innik
