// The soadyn chain file (io/chain_file.hpp, docs/chain-format.md): a
// hand-written file of every joint type read back with hand-checked values,
// round trips through format_chain_file, the bundled JSON models, and one
// test per error, each naming its line.
#include "io/chain_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

using VecXd = VecX<double>;

// ---------------------------------------------------------------------------
// A hand-written file.

TEST(ChainFile, HandWrittenFileOfEveryJointType) {
  const Chain<double> m = load_chain_file(data_path("every_joint.json"));
  EXPECT_EQ(m.name(), "every_joint");
  EXPECT_TRUE(is_near(m.gravity(), Vec3<double>(0.5, 0, -9.8), 0, 0));
  ASSERT_EQ(m.n_links(), 7);
  const JointType types[] = {JointType::kPrismatic, JointType::kRevolute,  JointType::kCylindrical,
                             JointType::kUniversal, JointType::kSpherical, JointType::kPlanar,
                             JointType::kFree};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(m.link(i).joint.type, types[i]) << i;
  EXPECT_EQ(m.nq(), 1 + 1 + 2 + 2 + 4 + 3 + 7);
  EXPECT_EQ(m.nv(), 1 + 1 + 2 + 2 + 3 + 3 + 6);
  EXPECT_EQ(m.link(2).name, "drill");
  EXPECT_EQ(m.link(2).joint_name, "j_cylindrical");

  // Axes are normalised: [2, 0, 0] and the universal joint's [0, 0, 3].
  EXPECT_TRUE(is_near(m.link(0).joint.axis, Vec3<double>::UnitX(), 0, 0));
  EXPECT_TRUE(is_near(m.link(3).joint.axis2, Vec3<double>::UnitZ(), 0, 0));
  // Origins: a quarter turn about z carries x to y; a quarter roll carries y to z.
  EXPECT_TRUE(is_near(m.link(1).X_tree.p, Vec3<double>(0, 0, 0.2), 0, 0));
  EXPECT_TRUE(is_near((m.link(1).X_tree.R * Vec3<double>::UnitX()).eval(), Vec3<double>::UnitY(), 0,
                      1e-15));
  EXPECT_TRUE(is_near((m.link(5).X_tree.R * Vec3<double>::UnitY()).eval(), Vec3<double>::UnitZ(), 0,
                      1e-15));
  EXPECT_TRUE(is_near(m.link(0).X_tree.R, Mat3<double>::Identity(), 0, 0));

  // Inertias: mass, centre of mass, and the six moments about it (ixy mirrored).
  EXPECT_EQ(m.link(0).inertia.mass, 3);
  EXPECT_TRUE(is_near(m.link(0).inertia.com, Vec3<double>(0.1, 0, 0), 0, 0));
  Mat3<double> I;
  I << 0.01, 0.001, 0, 0.001, 0.01, 0, 0, 0, 0.005;
  EXPECT_TRUE(is_near(m.link(1).inertia.I_com, I, 0, 0));
  EXPECT_TRUE(is_near(m.link(1).inertia.com, Vec3<double>::Zero(), 0, 0));  // "com" defaults to 0

  // Joint data, per coordinate; absent limits are unbounded.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(m.q_lower()[0], -0.5);
  EXPECT_EQ(m.q_upper()[0], 0.5);
  EXPECT_EQ(m.velocity_limit()[0], 1);
  EXPECT_EQ(m.effort_limit()[0], 100);
  EXPECT_EQ(m.damping()[0], 2);
  EXPECT_EQ(m.armature()[0], 0.25);
  EXPECT_EQ(m.q_lower()[1], -inf);
  EXPECT_EQ(m.damping()[1], 0);
  const Joint<double>& cyl = m.link(2).joint;
  EXPECT_EQ(m.q_lower()[cyl.iq + 1], -1);
  EXPECT_EQ(m.q_upper()[cyl.iq + 1], 1);
  const Joint<double>& ball = m.link(4).joint;
  EXPECT_EQ(m.velocity_limit()[ball.iv + 2], 3);
  EXPECT_EQ(m.q_upper()[ball.iq], inf);

  // Frames: one on the base (link: null), one on a link.
  ASSERT_EQ(m.frames().size(), 2u);
  EXPECT_EQ(m.frames()[0].name, "table");
  EXPECT_EQ(m.frames()[0].link, -1);
  EXPECT_TRUE(is_near(m.frames()[0].X.p, Vec3<double>(1, 2, 0), 0, 0));
  EXPECT_EQ(m.frames()[1].link, 2);
  EXPECT_EQ(m.find_frame("drill_tip"), 1);
}

// ---------------------------------------------------------------------------
// Round trips.

void expect_same_chain(const Chain<double>& a, const Chain<double>& b) {
  // Rotations pass through roll-pitch-yaw and back: a few ulps.
  constexpr double kRotationTol = 1e-15;
  EXPECT_EQ(a.name(), b.name());
  EXPECT_TRUE(is_near(a.gravity(), b.gravity(), 0, 0));
  ASSERT_EQ(a.n_links(), b.n_links());
  for (int i = 0; i < a.n_links(); ++i) {
    SCOPED_TRACE("link " + std::to_string(i));
    const Link<double>& la = a.link(i);
    const Link<double>& lb = b.link(i);
    EXPECT_EQ(la.name, lb.name);
    EXPECT_EQ(la.joint_name, lb.joint_name);
    EXPECT_EQ(la.joint.type, lb.joint.type);
    if (la.joint.type == JointType::kRevolute || la.joint.type == JointType::kPrismatic ||
        la.joint.type == JointType::kCylindrical || la.joint.type == JointType::kUniversal) {
      EXPECT_TRUE(is_near(la.joint.axis, lb.joint.axis, 0, 0));
    }
    if (la.joint.type == JointType::kUniversal) {
      EXPECT_TRUE(is_near(la.joint.axis2, lb.joint.axis2, 0, 0));
    }
    EXPECT_TRUE(is_near(la.X_tree.p, lb.X_tree.p, 0, 0));
    EXPECT_TRUE(is_near(la.X_tree.R, lb.X_tree.R, 0, kRotationTol));
    EXPECT_EQ(la.inertia.mass, lb.inertia.mass);
    EXPECT_TRUE(is_near(la.inertia.com, lb.inertia.com, 0, 0));
    // The file holds the upper triangle: an input asymmetric by an ulp comes back symmetric.
    EXPECT_TRUE(is_near(la.inertia.I_com, lb.inertia.I_com, kEps<double>));
  }
  // Exactly equal, infinite (unbounded) entries included.
  EXPECT_TRUE(a.q_lower() == b.q_lower()) << a.q_lower().transpose() << "\n"
                                          << b.q_lower().transpose();
  EXPECT_TRUE(a.q_upper() == b.q_upper()) << a.q_upper().transpose() << "\n"
                                          << b.q_upper().transpose();
  EXPECT_TRUE(a.velocity_limit() == b.velocity_limit());
  EXPECT_TRUE(a.effort_limit() == b.effort_limit());
  EXPECT_TRUE(a.damping() == b.damping());
  EXPECT_TRUE(a.armature() == b.armature());
  ASSERT_EQ(a.frames().size(), b.frames().size());
  for (size_t k = 0; k < a.frames().size(); ++k) {
    EXPECT_EQ(a.frames()[k].name, b.frames()[k].name);
    EXPECT_EQ(a.frames()[k].link, b.frames()[k].link);
    EXPECT_TRUE(is_near(a.frames()[k].X.p, b.frames()[k].X.p, 0, 0));
    EXPECT_TRUE(is_near(a.frames()[k].X.R, b.frames()[k].X.R, 0, kRotationTol));
  }
}

// Every joint type, with random geometry (including rotations near pitch ±90°,
// where roll-pitch-yaw is singular), limits, damping, armature and frames.
TEST(ChainFile, RoundTripOfEveryJointType) {
  const Chain<double> random = random_mixed_chain(7, 5);
  ChainBuilder<double> b("round \"trip\"\\");
  const JointType types[] = {JointType::kRevolute,  JointType::kPrismatic, JointType::kCylindrical,
                             JointType::kUniversal, JointType::kSpherical, JointType::kPlanar,
                             JointType::kFree};
  for (int i = 0; i < 7; ++i) {
    const Link<double>& l = random.link(i);
    JointLimits lim;
    lim.lower = -0.5 - i;
    lim.upper = 0.25 * i;
    lim.velocity = 1.5 + i;
    lim.effort = i == 3 ? lim.effort : 10.0 * i;
    lim.damping = 0.1 * i;
    lim.armature = i % 2 ? 0.01 : 0.0;
    Transform<double> X = l.X_tree;
    if (i == 2) X.R = rotation_from_rpy(0.3, std::numbers::pi / 2, -1.1);
    if (i == 4) X.R = rotation_from_rpy(2.0, -std::numbers::pi / 2 + 1e-9, 0.4);
    b.add_link("link_" + std::to_string(i), "joint_" + std::to_string(i), types[i], X, l.inertia,
               l.joint.axis, lim, l.joint.axis2);
  }
  b.add_frame("on_base", -1, random.link(0).X_tree);
  b.add_frame("on_tip", 6, random.link(3).X_tree);
  b.gravity(Vec3<double>(0.1, -0.2, -9.7));
  const Chain<double> original = b.build();
  const std::string text = format_chain_file(original);
  SCOPED_TRACE(text);
  expect_same_chain(original, parse_chain_file(text, "<round trip>"));
}

// URDF → chain file: the same chain, with the same dynamics.
TEST(ChainFile, RoundTripOfTheBundledArms) {
  for (const Chain<double>& arm : bundled_arms()) {
    SCOPED_TRACE(arm.name());
    const Chain<double> back = parse_chain_file(format_chain_file(arm), arm.name() + ".json");
    expect_same_chain(arm, back);
    const RandomState s = random_state(arm, 3);
    Workspace<double> wa(arm);
    Workspace<double> wb(back);
    VecXd qa(arm.nv());
    VecXd qb(arm.nv());
    aba(arm, wa, s.q, s.v, s.u, qa);
    aba(back, wb, s.q, s.v, s.u, qb);
    // Only the rotations differ, by ≲ 1e-16: the accelerations by κ(𝔐) times that.
    EXPECT_TRUE(is_near(qb, qa, 1e-11, 1e-11));
  }
}

// ---------------------------------------------------------------------------
// The bundled models.

TEST(ChainFile, BundledModelsLoad) {
  const Chain<double> arm = load_model(model_path("humanoid_arm.json"));
  EXPECT_EQ(arm.name(), "humanoid_arm");
  ASSERT_EQ(arm.n_links(), 4);
  EXPECT_EQ(arm.link(0).joint.type, JointType::kFree);
  EXPECT_EQ(arm.link(1).joint.type, JointType::kSpherical);
  EXPECT_EQ(arm.link(2).joint.type, JointType::kRevolute);
  EXPECT_EQ(arm.link(3).joint.type, JointType::kUniversal);
  EXPECT_EQ(arm.nq(), 7 + 4 + 1 + 2);
  EXPECT_EQ(arm.nv(), 6 + 3 + 1 + 2);
  EXPECT_GE(arm.find_frame("tool"), 0);

  const Chain<double> rope = load_model(model_path("spherical_chain.json"));
  EXPECT_EQ(rope.n_links(), 5);
  EXPECT_EQ(rope.nq(), 20);
  EXPECT_EQ(rope.nv(), 15);
  for (const Link<double>& l : rope.links()) EXPECT_EQ(l.joint.type, JointType::kSpherical);
}

// Unactuated at rest, the mobile humanoid falls freely: the base accelerates
// at g (in its own frame, Rᵀ g) and no joint moves relative to its parent.
TEST(ChainFile, HumanoidFallsFreely) {
  const Chain<double> arm = load_model(model_path("humanoid_arm.json"));
  const RandomState s = random_state(arm, 4);
  Workspace<double> ws(arm);
  VecXd qdd(arm.nv());
  aba(arm, ws, s.q, VecXd::Zero(arm.nv()), VecXd::Zero(arm.nv()), qdd);
  const Eigen::Quaterniond base(s.q[3], s.q[4], s.q[5], s.q[6]);
  VecXd expected = VecXd::Zero(arm.nv());
  expected.segment<3>(3) = base.toRotationMatrix().transpose() * arm.gravity();
  // The 4-link solve loses κ(𝔐) ε ≈ 1e-12 (a 25 kg torso carrying a 0.5 kg hand).
  EXPECT_TRUE(is_near(qdd, expected, 1e-10, 1e-10));
}

// ---------------------------------------------------------------------------
// Errors: each names the line (every document below states its own lines).

void expect_error(const std::string& text, int line, const std::string& phrase) {
  try {
    parse_chain_file(text, "model.json");
    ADD_FAILURE() << "no error; expected line " << line << ": " << phrase;
  } catch (const ModelError& e) {
    const std::string what = e.what();
    const std::string prefix = "model.json:" + std::to_string(line) + ": ";
    EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
    EXPECT_NE(what.find(phrase), std::string::npos) << what;
  }
}

// A one-link chain whose second to fifth lines (the joint, its origin, the
// inertial and the link's closing) are given; lines 1 and 6–7 are fixed.
std::string one_link(const std::string& joint, const std::string& inertial,
                     const std::string& extra_link_key = "") {
  return "{\"links\": [\n"        // line 1
         "  {\"name\": \"a\",\n"  // line 2
         "   \"joint\": " +
         joint +
         ",\n"  // line 3
         "   \"inertial\": " +
         inertial + extra_link_key +
         "\n"     // line 4
         "  }\n"  // line 5
         "]}\n";  // line 6
}
const std::string kJoint = R"({"name": "j", "type": "revolute", "axis": [0, 0, 1]})";
const std::string kInertial = R"({"mass": 1, "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})";

TEST(ChainFileErrors, ValidBaseDocumentLoads) {
  EXPECT_EQ(parse_chain_file(one_link(kJoint, kInertial), "model.json").n_links(), 1);
}

TEST(ChainFileErrors, MalformedJsonCitesTheLine) {
  expect_error("{\"links\": [\n  {\"name\": \"a\"\n   \"joint\": {}}\n]}", 3,
               "expected '}' or ','");
  expect_error("{\"links\": [\n\n  {\"name\": \"a,\n}]}", 3, "unterminated string");
  expect_error("{\"links\": []}\n\nx", 3, "after the top-level value");
  expect_error("{\"name\": \"a\\q\"}", 1, "unknown escape");
  expect_error("{\"links\": [1, 2,]}", 1, "expected a value");
  expect_error("\n{\"name\": \"x\", \"name\": \"y\"}", 2, "duplicate key \"name\"");
  expect_error(std::string(100, '['), 1, "nesting deeper than 64");
  expect_error("", 1, "end of file");
}

TEST(ChainFileErrors, NonFiniteNumbers) {
  expect_error(one_link(kJoint, R"({"mass": NaN, "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "NaN and Infinity are not JSON numbers");
  expect_error(one_link(kJoint, R"({"mass": 1e999, "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "1e999 is outside the range");
  expect_error(one_link(kJoint, R"({"mass": -Infinity, "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "a number needs digits after '-'");
}

TEST(ChainFileErrors, MissingRequiredKeys) {
  expect_error(one_link(R"({"name": "j", "axis": [0, 0, 1]})", kInertial), 3,
               "lacks the required key \"type\"");
  expect_error(one_link(kJoint, R"({"inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "lacks the required key \"mass\"");
  expect_error(one_link(kJoint, R"({"mass": 1})"), 4, "lacks the required key \"inertia\"");
  expect_error(one_link(R"({"name": "j", "type": "revolute"})", kInertial), 3,
               "a revolute joint needs \"axis\"");
  expect_error(one_link(R"({"name": "j", "type": "universal", "axis": [1, 0, 0]})", kInertial), 3,
               "needs \"axis2\"");
  expect_error("{\"name\": \"x\",\n \"gravity\": [0, 0, -9.81]}", 1,
               "lacks the required key \"links\"");
  expect_error("{\"links\": [\n  {\"name\": \"a\", \"inertial\": {}}]}", 2,
               "lacks the required key \"joint\"");
}

TEST(ChainFileErrors, ValuesOfTheWrongType) {
  expect_error(one_link(kJoint, R"({"mass": "heavy", "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "\"mass\" must be a number, not a string");
  expect_error(one_link(R"({"name": "j", "type": "revolute", "axis": [0, 1]})", kInertial), 3,
               "\"axis\" must be an array of 3 numbers");
  expect_error(one_link(R"({"name": "j", "type": "revolute", "axis": [0, "1", 0]})", kInertial), 3,
               "must be a number, not a string");
  expect_error(one_link(kJoint, R"({"mass": 1, "inertia": [0.1, 0, 0, 0.1, 0]})"), 4,
               "array of 6 numbers");
  expect_error("{\"links\": [\n  {\"name\": 7}]}", 2, "\"name\" must be a string");
  expect_error("[1, 2]", 1, "one JSON object");
  expect_error("{\"links\": {}}", 1, "\"links\" must be an array");
  expect_error("{\n\"links\": []}", 2, "\"links\" is empty");
}

TEST(ChainFileErrors, UnknownKeysAndJointTypes) {
  expect_error(one_link(R"({"name": "j", "type": "ball"})", kInertial), 3,
               "unknown joint type 'ball' (expected revolute, prismatic, cylindrical, universal, "
               "spherical, planar, free)");
  expect_error(one_link(kJoint, kInertial, R"(, "inertia": {})"), 4, "unknown key \"inertia\"");
  expect_error(
      one_link(R"({"name": "j", "type": "revolute", "axis": [0, 0, 1], "axes": 1})", kInertial), 3,
      "unknown key \"axes\"");
  expect_error(one_link(R"({"name": "j", "type": "spherical", "axis": [0, 0, 1]})", kInertial), 3,
               "a spherical joint takes no \"axis\"");
}

TEST(ChainFileErrors, BadInertias) {
  // Principal moments 1, 1, 3 violate I1 + I2 ≥ I3.
  expect_error(one_link(kJoint, R"({"mass": 1, "inertia": [1, 0, 0, 1, 0, 3]})"), 4,
               "triangle inequality");
  expect_error(one_link(kJoint, R"({"mass": -1, "inertia": [0.1, 0, 0, 0.1, 0, 0.1]})"), 4,
               "negative mass");
  expect_error(one_link(kJoint, R"({"mass": 1, "inertia": [0.1, 0, 0, -0.1, 0, 0.1]})"), 4,
               "not positive semi-definite");
}

TEST(ChainFileErrors, BadJointData) {
  expect_error(one_link(R"({"name": "j", "type": "revolute", "axis": [0, 0, 0]})", kInertial), 3,
               "joint axis is zero");
  expect_error(one_link(R"({"name": "j", "type": "universal", "axis": [1, 0, 0],
                            "axis2": [2, 0, 0]})",
                        kInertial),
               3, "universal joint axes are parallel");
  expect_error(one_link(R"({"name": "j", "type": "revolute", "axis": [0, 0, 1],
                            "limits": {"lower": 1, "upper": -1}})",
                        kInertial),
               4, "\"lower\" is above \"upper\"");  // the "limits" object's line
  expect_error(one_link(R"({"name": "j", "type": "spherical", "limits": {"upper": 1}})", kInertial),
               3, "take no \"upper\" limit");
  expect_error(
      one_link(R"({"name": "j", "type": "revolute", "axis": [0, 0, 1], "damping": -1})", kInertial),
      3, "\"damping\" must not be negative");
}

TEST(ChainFileErrors, DuplicateNames) {
  const std::string two_links =
      "{\"links\": [\n"
      "  {\"name\": \"a\", \"joint\": {\"name\": \"j1\", \"type\": \"spherical\"},\n"
      "   \"inertial\": {\"mass\": 1, \"inertia\": [1, 0, 0, 1, 0, 1]}},\n"
      "  {\"name\": \"%L\", \"joint\": {\"name\": \"%J\", \"type\": \"spherical\"},\n"
      "   \"inertial\": {\"mass\": 1, \"inertia\": [1, 0, 0, 1, 0, 1]}}\n"
      "],\n"
      " \"frames\": [{\"name\": \"f\", \"link\": null},\n"
      "            {\"name\": \"%F\", \"link\": \"%T\"}]}\n";
  auto doc = [&two_links](const std::string& link, const std::string& joint,
                          const std::string& frame, const std::string& target) {
    std::string s = two_links;
    for (const auto& [key, value] : {std::pair{"%L", link}, std::pair{"%J", joint},
                                     std::pair{"%F", frame}, std::pair{"%T", target}})
      s.replace(s.find(key), 2, value);
    return s;
  };
  EXPECT_EQ(parse_chain_file(doc("b", "j2", "g", "b"), "model.json").frames()[1].link, 1);
  expect_error(doc("a", "j2", "g", "b"), 4, "duplicate link name 'a'");
  expect_error(doc("b", "j1", "g", "b"), 4, "duplicate joint name 'j1'");
  expect_error(doc("b", "j2", "f", "b"), 8, "duplicate frame name 'f'");
  expect_error(doc("b", "j2", "g", "c"), 8, "frame 'g' is attached to an unknown link 'c'");
}

TEST(ChainFileErrors, MissingFile) {
  try {
    load_chain_file(data_path("no_such_model.json"));
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_model.json: cannot open the file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace soadyn::test
