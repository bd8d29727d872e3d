// Errors of the batched API: a joint inertia D(k) that is not positive
// definite (massless outboard links) throws NumericalError naming the joint,
// as core::aba does; wrong shapes and a workspace of another model throw
// InputError.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/matchers.hpp"

namespace soadyn::simd::test {
namespace {

// Two revolute links, the outer one massless: D(k) of the outer joint is 0.
Chain<double> massless_tip(JointType tip_type) {
  ChainBuilder<double> b("massless_tip");
  Transform<double> X;
  X.p = Vec3<double>(0, 0, 0.5);
  RigidInertia<double> body{1.0, Vec3<double>(0.1, 0, 0.2), Mat3<double>::Identity() * 0.01};
  b.add_link("a", "shoulder", JointType::kRevolute, X, body, Vec3<double>::UnitY());
  b.add_link("b", "wrist", tip_type, X, RigidInertia<double>{}, Vec3<double>::UnitX());
  return b.build();
}

TEST(SimdErrors, SingularJointInertiaNamesTheJointLikeCoreAba) {
  for (JointType type : {JointType::kRevolute, JointType::kSpherical}) {
    const Chain<double> chain = massless_tip(type);
    SCOPED_TRACE(joint_type_name(type));
    const RowStates s = random_states(chain, 9, 3);
    Workspace<double> ref_ws(chain);
    VecX<double> qdd(chain.nv());
    EXPECT_THROW(soadyn::aba(chain, ref_ws, s.q[0], s.v[0], s.u[0], qdd), NumericalError);
    const BatchModel<double> model(chain);
    BatchWorkspace<double> ws(model);
    SoaStates<double> x(s, chain.nq(), chain.nv());
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      try {
        batch_aba(model, ws, x.q, x.v, x.u, x.out, isa);
        ADD_FAILURE() << "no NumericalError";
      } catch (const NumericalError& e) {
        EXPECT_TRUE(soadyn::test::contains(e.what(), "joint 'wrist' (link 'b')"));
      }
      EXPECT_THROW(simd::aba(model, ws, s.q[0], s.v[0], s.u[0], qdd, isa), NumericalError);
    }
  }
}

TEST(SimdErrors, WrongShapesAreInputErrors) {
  const Chain<double> chain = soadyn::test::bundled_arms()[0];
  const BatchModel<double> model(chain);
  BatchWorkspace<double> ws(model);
  const RowStates s = random_states(chain, 10, 1);
  SoaStates<double> x(s, chain.nq(), chain.nv());
  SoaBatch<double> short_v(chain.nv() - 1, 10), other_batch(chain.nv(), 11);
  EXPECT_THROW(batch_aba(model, ws, x.q, short_v, x.u, x.out), InputError);
  EXPECT_THROW(batch_aba(model, ws, x.q, x.v, other_batch, x.out), InputError);
  EXPECT_THROW(batch_rnea(model, ws, x.q, x.v, x.u, other_batch), InputError);
  VecX<double> qdd(chain.nv() + 1);
  EXPECT_THROW(simd::aba(model, ws, s.q[0], s.v[0], s.u[0], qdd), InputError);
  const Chain<double> chain40 = soadyn::test::random_rp_chain(40, 1);
  const BatchModel<double> bigger(chain40);
  BatchWorkspace<double> small_ws(model);  // sized for the 7-link arm
  const RowStates sb = random_states(chain40, 3, 1);
  SoaStates<double> xb(sb, chain40.nq(), chain40.nv());
  EXPECT_THROW(batch_aba(bigger, small_ws, xb.q, xb.v, xb.u, xb.out), InputError);
}

}  // namespace
}  // namespace soadyn::simd::test
