// URDF loading: the bundled arms, fixed-joint merging (mass, centre of mass,
// frames), a fixture URDF against its closed form, and every error case giving
// ModelError with file:line and the named link, joint or attribute.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "io/model_file.hpp"
#include "io/urdf.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/planar_pendulum.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

TEST(Urdf, PandaHasSevenJointsWithTheHandMergedIntoLinkSeven) {
  const Chain<double> panda = load_model(model_path("panda.urdf"));
  EXPECT_EQ(panda.name(), "panda");
  ASSERT_EQ(panda.n_links(), 7);
  EXPECT_EQ(panda.nq(), 7);
  EXPECT_EQ(panda.nv(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(panda.link(i).name, "panda_link" + std::to_string(i + 1));
    EXPECT_EQ(panda.link(i).joint_name, "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(panda.link(i).joint.type, JointType::kRevolute);
  }
  // <mass> of panda_link7, panda_link8, panda_hand, panda_hand_tcp and the two fingers.
  const double m7 = 0.735522, m_hand = 0.73, m_finger = 0.015;
  const RigidInertia<double>& tip = panda.link(6).inertia;
  EXPECT_NEAR(tip.mass, m7 + 0 + m_hand + 0 + 2 * m_finger, 1e-15);
  // Centres of mass in link 7's frame: link 8 is 0.107 along z; the hand is
  // turned −45° about z, so its (−0.01, 0, 0.03) becomes (−0.01 c, 0.01 c, 0.137);
  // the fingers sit 0.0584 above the hand origin.
  const double c = std::cos(std::numbers::pi / 4);
  const Eigen::Vector3d c7(1.0517e-02, -4.252e-03, 6.1597e-02);
  const Eigen::Vector3d c_hand(-0.01 * c, 0.01 * c, 0.107 + 0.03);
  const Eigen::Vector3d c_finger(0, 0, 0.107 + 0.0584);
  const Eigen::Vector3d com = (m7 * c7 + m_hand * c_hand + 2 * m_finger * c_finger) / tip.mass;
  EXPECT_TRUE(is_near(tip.com, com, 0, 1e-15));
  // The merged inertia is still a valid body.
  EXPECT_NO_THROW(validate_inertia(tip, "panda_link7"));
  // Joint data from <limit> and <dynamics>.
  EXPECT_DOUBLE_EQ(panda.q_lower()[0], -2.8973);
  EXPECT_DOUBLE_EQ(panda.q_upper()[0], 2.8973);
  EXPECT_DOUBLE_EQ(panda.effort_limit()[0], 87.0);
  EXPECT_DOUBLE_EQ(panda.velocity_limit()[6], 2.61);
  EXPECT_DOUBLE_EQ(panda.damping()[3], 0.003);
  EXPECT_EQ(panda.armature(), Eigen::VectorXd::Zero(7));
}

TEST(Urdf, MergedLinksAreFrames) {
  const Chain<double> panda = load_model(model_path("panda.urdf"));
  for (const char* name : {"panda_link8", "panda_hand", "panda_hand_tcp", "panda_leftfinger",
                           "panda_rightfinger", "panda_link7"}) {
    SCOPED_TRACE(name);
    const int f = panda.find_frame(name);
    ASSERT_GE(f, 0);
    EXPECT_EQ(panda.frames()[static_cast<size_t>(f)].link, 6);
  }
  const int base = panda.find_frame("panda_link0");
  ASSERT_GE(base, 0);
  EXPECT_EQ(panda.frames()[static_cast<size_t>(base)].link, -1);
  // panda_hand_tcp: 0.107 + 0.1034 along link 7's z, turned −45° about z.
  const Transform<double>& X =
      panda.frames()[static_cast<size_t>(panda.find_frame("panda_hand_tcp"))].X;
  EXPECT_TRUE(is_near(X.p, Eigen::Vector3d(0, 0, 0.2104), 0, 1e-15));
  const double c = std::cos(std::numbers::pi / 4);
  EXPECT_TRUE(is_near(X.R.col(0), Eigen::Vector3d(c, -c, 0), 0, 1e-15));
  EXPECT_EQ(panda.find_frame("no_such_frame"), -1);
}

TEST(Urdf, Ur5HasSixJoints) {
  const Chain<double> ur5 = load_model(model_path("ur5.urdf"));
  EXPECT_EQ(ur5.nq(), 6);
  EXPECT_EQ(ur5.nv(), 6);
  EXPECT_EQ(ur5.link(0).joint_name, "shoulder_pan_joint");
  EXPECT_EQ(ur5.link(5).name, "wrist_3_link");
  for (const char* name : {"ee_link", "tool0"}) {
    SCOPED_TRACE(name);
    ASSERT_GE(ur5.find_frame(name), 0);
    EXPECT_EQ(ur5.frames()[static_cast<size_t>(ur5.find_frame(name))].link, 5);
  }
  for (const char* name : {"world", "base_link", "base"}) {
    SCOPED_TRACE(name);
    ASSERT_GE(ur5.find_frame(name), 0);
    EXPECT_EQ(ur5.frames()[static_cast<size_t>(ur5.find_frame(name))].link, -1);
  }
  // The base's 4 kg hang on the fixed world and do not enter the chain.
  EXPECT_DOUBLE_EQ(ur5.link(0).inertia.mass, 3.7);
}

// tests/data/two_link_pendulum.urdf describes the closed-form pendulum of
// tests/support/planar_pendulum.hpp; rounding only (see pendulum_test.cpp).
TEST(Urdf, TwoLinkPendulumFixtureMatchesItsClosedForm) {
  const Chain<double> model = load_urdf(data_path("two_link_pendulum.urdf"));
  ASSERT_EQ(model.nv(), 2);
  EXPECT_EQ(model.frames()[static_cast<size_t>(model.find_frame("tip"))].link, 1);
  EXPECT_DOUBLE_EQ(model.damping()[1], 0.25);
  EXPECT_TRUE(std::isinf(model.q_upper()[0]));  // continuous
  EXPECT_DOUBLE_EQ(model.q_upper()[1], 3.0);
  const PlanarParams p;
  Workspace<double> ws(model);
  Eigen::VectorXd tau(2);
  Eigen::MatrixXd M(2, 2);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RandomState s = random_state(model, seed, 2.0);
    const ClosedForm f = two_link_closed_form(p, s.q, s.v);
    rnea(model, ws, s.q, s.v, s.u, tau);
    EXPECT_TRUE(is_near(tau, f.tau(s.u), 1e-12, 1e-13));
    crba(model, ws, s.q, M);
    EXPECT_TRUE(is_near(M, f.mass_matrix, 1e-12, 1e-13));
  }
}

// Each URDF must fail with "<source>:<line>: …" naming `part`.
void expect_urdf_error(const std::string& xml, int line, const std::string& part) {
  try {
    parse_urdf(xml, "test.urdf");
    ADD_FAILURE() << "no ModelError; expected line " << line << ": " << part;
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("test.urdf:" + std::to_string(line) + ": ", 0), 0u) << what;
    EXPECT_TRUE(contains(what, part));
  }
}

// A valid one-joint URDF; each error case edits one piece of it.
const std::string kValid = R"(<robot name="r">
  <link name="base"/>
  <link name="a">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <origin xyz="0 0 1"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
)";

std::string edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Urdf, ValidTemplateLoads) {
  const Chain<double> c = parse_urdf(kValid, "test.urdf");
  EXPECT_EQ(c.nv(), 1);
  EXPECT_TRUE(is_near(c.link(0).X_tree.p, Eigen::Vector3d(0, 0, 1), 0, 0));
}

TEST(Urdf, BranchingChainNamesTheBranchingLink) {
  const std::string path = data_path("branching.urdf");
  try {
    load_urdf(path);
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ":34: ", 0), 0u) << what;  // the second moving joint
    EXPECT_TRUE(contains(what, "the chain branches at link 'torso'"));
    EXPECT_TRUE(contains(what, "'left_shoulder' and 'right_shoulder'"));
  }
}

TEST(Urdf, MissingParentLink) {
  expect_urdf_error(edit(R"(<parent link="base"/>)", R"(<parent link="ghost"/>)"), 9,
                    "joint 'j' names a missing parent link 'ghost'");
}

TEST(Urdf, UnknownJointType) {
  expect_urdf_error(edit(R"(type="revolute")", R"(type="ball")"), 9,
                    "joint 'j' has unknown type 'ball'");
}

TEST(Urdf, DuplicateLinkName) {
  expect_urdf_error(edit(R"(<link name="a">)", R"(<link name="base">)"), 3,
                    "duplicate link name 'base'");
}

TEST(Urdf, MalformedXml) {
  // tinyxml2 reports the unclosed element's line and name.
  expect_urdf_error(edit(R"(<child link="a"/>)", R"(<child link="a">)"), 11, "malformed XML");
  expect_urdf_error(edit(R"(<child link="a"/>)", R"(<child link="a">)"), 11, "name=child");
}

TEST(Urdf, NonNumberInXyz) {
  expect_urdf_error(edit(R"(<origin xyz="0 0 1"/>)", R"(<origin xyz="0 zero 1"/>)"), 12,
                    R"(<origin xyz="0 zero 1">: not a number)");
  expect_urdf_error(edit(R"(<origin xyz="0 0 1"/>)", R"(<origin xyz="0 1"/>)"), 12,
                    "expected 3 numbers, got 2");
}

TEST(Urdf, NegativeMass) {
  expect_urdf_error(edit(R"(<mass value="1"/>)", R"(<mass value="-1"/>)"), 4,
                    "link 'a': negative mass -1");
}

TEST(Urdf, InertiaViolatingTheTriangleInequality) {
  expect_urdf_error(edit(R"(izz="0.1")", R"(izz="0.5")"), 4,
                    "link 'a': principal moments 0.1, 0.1, 0.5 violate the triangle inequality");
}

TEST(Urdf, ZeroAxis) {
  expect_urdf_error(edit(R"(<axis xyz="0 0 1"/>)", R"(<axis xyz="0 0 0"/>)"), 13,
                    "joint 'j': axis is zero");
}

TEST(Urdf, OtherStructuralErrors) {
  expect_urdf_error(edit(R"(<child link="a"/>)", R"(<child link="nowhere"/>)"), 9,
                    "joint 'j' names a missing child link 'nowhere'");
  expect_urdf_error(edit(R"(<joint name="j")", R"(<joint)"), 9,
                    "<joint> lacks the attribute 'name'");
  expect_urdf_error(edit(R"(<mass value="1"/>)", ""), 4, "link 'a': <inertial> lacks <mass>");
  // (found by the fuzzer in a build with assertions: a moment missing or
  // malformed in the middle of the inertia matrix aborted there)
  expect_urdf_error(edit(R"(iyy="0.1")", ""), 6, "<inertia> lacks the attribute 'iyy'");
  expect_urdf_error(edit(R"(iyz="0")", R"(iyz="x")"), 6, "iyz");
  expect_urdf_error(edit(R"(<link name="base"/>)", R"(<link name="base"/><link name="island"/>)"),
                    2, "more than one root link");
}

// Errors found only once the whole chain is assembled have no single line;
// they still name the file and the chain.
TEST(Urdf, ChainErrorsNameTheFile) {
  try {
    parse_urdf(R"(<robot name="r"><link name="only"/></robot>)", "test.urdf");
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "test.urdf: chain 'r' has no moving joints");
  }
}

TEST(Urdf, UnreadableFiles) {
  EXPECT_THROW(load_urdf(data_path("does_not_exist.urdf")), ModelError);
  try {
    load_model(data_path("model.obj"));
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& e) {
    EXPECT_TRUE(contains(e.what(), "model.obj: unknown model format"));
  }
}

}  // namespace
}  // namespace soadyn::test
