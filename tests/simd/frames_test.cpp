// The batched frames kernel (simd/batch_frames.hpp) against core: world poses
// against forward_kinematics + frame_pose, spatial velocities against
// velocities_and_coriolis (V(k), Eq. 17a) moved to the frame, on every ISA and
// the emulated W = 4 lanes, in float and double, on the bundled arms and on
// random chains of every joint type with frames attached at random offsets
// (and one on the base); and the velocities against a central finite
// difference of the kernel's own poses along q ⊕ h β. The AB kernel's frames
// variant (batch_aba_frames) against batch_aba (β̇ and check bit for bit),
// the frames kernel (poses bit for bit) and core (the tolerances below).
//
// Tolerances (worst absolute error over the states; positions in m on chains
// whose links are ≤ 1 m apart, so |p| ≤ n; quaternions and rotations are
// O(1); velocities relative to 1 + |V|):
//  * double: 1e-13 · (1 + n) — the kernel and core take different routes that
//    are equal in exact arithmetic (rotated link frames, fused multiply-adds),
//    so they differ by a few ε per link (measured: 4e-16 on the arms, 3.6e-14
//    on 32 links).
//  * float, against the double reference on the float-rounded inputs:
//    1e-6 · (1 + n), a few ε_f = 6e-8 per link (measured: 2e-7 on the arms,
//    5.9e-6 on 32 links).
//  * finite difference (double, h = 1e-5, central): truncation h² |V|³ / 6 and
//    rounding ε / h ≈ 2e-11 per unit of pose; 1e-8 · (1 + |V|) for the random
//    states' velocities of a few rad/s over up to 7 links (measured ≤ 5.3e-10).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/joint.hpp"
#include "core/kinematics.hpp"
#include "simd/batch_frames.hpp"

#define SOADYN_SIMD_NS emulated_frames_test
#include "simd/emulated.hpp"
#include "simd/kernels/aba_frames_kernel.hpp"
#include "simd/kernels/frames_kernel.hpp"
#include "tests/simd/simd_test_util.hpp"

namespace soadyn::simd::test {
namespace {

constexpr int kStates = 61;  // not a multiple of any W: the staged partial block runs too
constexpr std::uint64_t kSeed = 31;

// `model` with, beside its own frames, one frame on every link at a random
// pose in the link (a rotation about a random axis, an offset up to 0.3 m) and
// one on the base.
Chain<double> with_offset_frames(const Chain<double>& model, std::uint64_t seed) {
  ChainBuilder<double> b(model.name());
  for (const Link<double>& l : model.links())
    b.add_link(l.name, l.joint_name, l.joint.type, l.X_tree, l.inertia, l.joint.axis, JointLimits{},
               l.joint.axis2);
  for (const Frame<double>& f : model.frames()) b.add_frame(f.name, f.link, f.X);
  std::srand(static_cast<unsigned>(seed));
  auto uniform = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  for (int i = -1; i < model.n_links(); ++i) {
    const Vec3<double> axis = Vec3<double>(uniform(), uniform(), uniform()).normalized();
    Transform<double> X;
    X.R = Eigen::AngleAxisd(3 * uniform(), axis).toRotationMatrix();
    X.p = 0.3 * Vec3<double>(uniform(), uniform(), uniform());
    b.add_frame("offset_frame_" + std::to_string(i + 1), i, X);
  }
  b.gravity(model.gravity());
  return b.build();
}

std::vector<int> all_frames(const Chain<double>& model) {
  std::vector<int> f(model.frames().size());
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = static_cast<int>(k);
  return f;
}

// core's answer for one state: 7 pose numbers (w ≥ 0) and 6 velocity numbers per frame.
struct CoreFrames {
  std::vector<VecX<double>> pose, velocity;  // per frame
};
CoreFrames core_frames(const Chain<double>& model, const std::vector<int>& frames,
                       const VecX<double>& q, const VecX<double>& v) {
  Workspace<double> ws(model);
  forward_kinematics(model, ws, q);
  velocities_and_coriolis(model, ws, q, v);
  CoreFrames out;
  for (int f : frames) {
    const Frame<double>& fr = model.frames()[static_cast<std::size_t>(f)];
    const Transform<double> X = frame_pose(model, ws, f);
    Eigen::Quaterniond quat(X.R);
    if (quat.w() < 0) quat.coeffs() = -quat.coeffs();
    VecX<double> pose(7);
    pose << X.p, quat.w(), quat.x(), quat.y(), quat.z();
    out.pose.push_back(pose);
    out.velocity.push_back(
        fr.link < 0 ? VecX<double>(Vec6<double>::Zero())
                    : VecX<double>(fr.X.motion_to_child(ws.V[static_cast<std::size_t>(fr.link)])));
  }
  return out;
}

// Lane b of rows [first, first + n) of an SoA array.
template <typename S>
VecX<double> rows_of(const SoaBatch<S>& x, int first, int n, int b) {
  VecX<double> r(n);
  for (int k = 0; k < n; ++k) r[k] = double(x.view()(first + k, b));
  return r;
}

// The kernel's quaternion up to sign against core's (q and −q agree when w ≈ 0).
double quaternion_error(const VecX<double>& pose, const VecX<double>& ref) {
  const Eigen::Vector4d a = pose.tail<4>(), r = ref.tail<4>();
  return std::min((a - r).cwiseAbs().maxCoeff(), (a + r).cwiseAbs().maxCoeff());
}

template <typename S>
struct Batch {
  Batch(const Chain<double>& m, const RowStates& s, int F)
      : q(to_soa<S>(s.q, m.nq())),
        v(to_soa<S>(s.v, m.nv())),
        poses(7 * F, s.size()),
        velocities(6 * F, s.size()) {}
  SoaBatch<S> q, v, poses, velocities;
};

template <typename S>
void expect_matches_core(const Chain<double>& model, const std::vector<int>& frames,
                         const RowStates& s, const Batch<S>& x, double tol) {
  double worst_pose = 0, worst_velocity = 0;
  for (int b = 0; b < s.size(); ++b) {
    // the reference on the inputs the kernel saw (rounded to S)
    const VecX<double> q = s.q[static_cast<std::size_t>(b)].cast<S>().template cast<double>();
    const VecX<double> v = s.v[static_cast<std::size_t>(b)].cast<S>().template cast<double>();
    const CoreFrames ref = core_frames(model, frames, q, v);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const int fi = static_cast<int>(f);
      const VecX<double> pose = rows_of(x.poses, 7 * fi, 7, b);
      const VecX<double> vel = rows_of(x.velocities, 6 * fi, 6, b);
      ASSERT_NEAR(pose.tail<4>().norm(), 1.0, 10 * std::numeric_limits<S>::epsilon());
      ASSERT_GE(pose[3], 0.0);
      worst_pose =
          std::max({worst_pose, (pose.head<3>() - ref.pose[f].head<3>()).cwiseAbs().maxCoeff(),
                    quaternion_error(pose, ref.pose[f])});
      worst_velocity = std::max(worst_velocity, (vel - ref.velocity[f]).cwiseAbs().maxCoeff() /
                                                    (1 + ref.velocity[f].norm()));
    }
  }
  EXPECT_LE(worst_pose, tol);
  EXPECT_LE(worst_velocity, tol);
}

template <typename S>
void check_against_core(double tol_per_link) {
  for (const NamedModel& m : test_models()) {
    if (m.n_links > 32) continue;
    SCOPED_TRACE(m.label);
    const Chain<double> model =
        with_offset_frames(m.model, kSeed + static_cast<std::uint64_t>(m.n_links));
    const std::vector<int> frames = all_frames(model);
    const int F = static_cast<int>(frames.size());
    const RowStates s = random_states(model, kStates, kSeed);
    const BatchModel<S> kernels(model);
    const BatchFrames<S> table(model, kernels, frames);
    BatchWorkspace<S> ws(kernels, table.staged_rows());
    const double tol = tol_per_link * (1 + m.n_links);
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      Batch<S> x(model, s, F);
      batch_frames(kernels, table, ws, x.q, x.v, x.poses, x.velocities, isa);
      expect_matches_core(model, frames, s, x, tol);
    }
    // the emulated W = 4 lanes (the lane-by-lane select), through the staged partial block
    Batch<S> x(model, s, F);
    const FramesKernelModel<S> t = table.table(kernels);
    KernelCall<S> call{};
    call.in[0] = {x.q.data(), x.q.view().stride, model.nq()};
    call.in[1] = {x.v.data(), x.v.view().stride, model.nv()};
    call.out[0] = {x.poses.data(), x.poses.view().stride, 7 * F};
    call.out[1] = {x.velocities.data(), x.velocities.view().stride, 6 * F};
    call.n_in = call.n_out = 2;
    call.count = static_cast<std::size_t>(kStates);
    call.scratch = ws.scratch();
    call.scratch_bytes = ws.bytes();
    emulated_frames_test::frames_lanes<Emulated<S, 4>>(t, call);
    expect_matches_core(model, frames, s, x, tol);
  }
}

TEST(SimdFrames, DoubleMatchesCoreFramePoseAndVelocity) {
  check_against_core<double>(1e-13);
}

TEST(SimdFrames, FloatMatchesCoreFramePoseAndVelocity) {
  check_against_core<float>(1e-6);
}

// How many entries of a and b differ in their bits (NaN = NaN when the bits agree).
template <typename S>
int differing(const SoaBatch<S>& a, const SoaBatch<S>& b) {
  int n = 0;
  for (int r = 0; r < a.view().rows; ++r)
    for (std::ptrdiff_t k = 0; k < a.view().batch; ++k) {
      const S x = a.view()(r, k), y = b.view()(r, k);
      n += std::memcmp(&x, &y, sizeof(S)) != 0;
    }
  return n;
}

template <typename S>
double worst_velocity_gap(const SoaBatch<S>& a, const SoaBatch<S>& b) {
  double worst = 0;
  for (std::ptrdiff_t k = 0; k < a.view().batch; ++k)
    for (int r = 0; r < a.view().rows; r += 6) {
      const VecX<double> x = rows_of(a, r, 6, static_cast<int>(k));
      const VecX<double> y = rows_of(b, r, 6, static_cast<int>(k));
      worst = std::max(worst, (x - y).cwiseAbs().maxCoeff() / (1 + y.norm()));
    }
  return worst;
}

// The AB kernel with the frames of its pass, on `isa` or (Isa::kScalar with
// emulated = true) the emulated W = 4 lanes through the staged partial block;
// and the same without frames, and the frames kernel, on the same states.
template <typename S>
struct AbaFramesRun {
  AbaFramesRun(const Chain<double>& model, const RowStates& s, int F)
      : with(model, s, F),
        frames_only(model, s, F),
        tau(to_soa<S>(s.u, model.nv())),
        qdd(model.nv(), s.size()),
        qdd_plain(model.nv(), s.size()),
        check(1, s.size()),
        check_plain(1, s.size()) {}
  Batch<S> with, frames_only;
  SoaBatch<S> tau, qdd, qdd_plain, check, check_plain;
};

template <typename S>
void run_emulated(const BatchModel<S>& kernels, const BatchFrames<S>& table, BatchWorkspace<S>& ws,
                  AbaFramesRun<S>& x, int nq, int nv, int F) {
  using Lanes = Emulated<S, 4>;
  const FramesKernelModel<S> t = table.table(kernels);
  auto call = [&](Batch<S>& b, std::initializer_list<KernelArg<S>> out, bool with_tau) {
    KernelCall<S> c{};
    c.in[0] = {b.q.data(), b.q.view().stride, nq};
    c.in[1] = {b.v.data(), b.v.view().stride, nv};
    c.in[2] = {x.tau.data(), x.tau.view().stride, nv};
    c.n_in = with_tau ? 3 : 2;
    for (const KernelArg<S>& o : out) c.out[c.n_out++] = o;
    c.count = static_cast<std::size_t>(b.q.view().batch);
    c.scratch = ws.scratch();
    c.scratch_bytes = ws.bytes();
    return c;
  };
  const std::ptrdiff_t st = x.qdd.view().stride;
  emulated_frames_test::aba_frames_lanes<Lanes>(
      t, call(x.with,
              {{x.qdd.data(), st, nv},
               {x.check.data(), x.check.view().stride, 1},
               {x.with.poses.data(), x.with.poses.view().stride, 7 * F},
               {x.with.velocities.data(), x.with.velocities.view().stride, 6 * F}},
              true));
  emulated_frames_test::aba_lanes<Lanes>(
      t,
      call(x.with, {{x.qdd_plain.data(), st, nv}, {x.check_plain.data(), x.check.view().stride, 1}},
           true));
  emulated_frames_test::frames_lanes<Lanes>(
      t, call(x.frames_only,
              {{x.frames_only.poses.data(), x.frames_only.poses.view().stride, 7 * F},
               {x.frames_only.velocities.data(), x.frames_only.velocities.view().stride, 6 * F}},
              false));
}

template <typename S>
void check_aba_frames(double tol_per_link) {
  for (const NamedModel& m : test_models()) {
    if (m.n_links > 32) continue;
    SCOPED_TRACE(m.label);
    const Chain<double> model =
        with_offset_frames(m.model, kSeed + 7 + static_cast<std::uint64_t>(m.n_links));
    const std::vector<int> frames = all_frames(model);
    const int F = static_cast<int>(frames.size());
    const RowStates s = random_states(model, kStates, kSeed + 2);
    const BatchModel<S> kernels(model);
    const BatchFrames<S> table(model, kernels, frames);
    BatchWorkspace<S> ws(kernels, table.staged_rows());
    const double tol = tol_per_link * (1 + m.n_links);
    std::vector<Isa> isas = supported_isas();
    isas.push_back(Isa::kScalar);  // once more: the emulated lanes
    for (std::size_t i = 0; i < isas.size(); ++i) {
      const bool emulated = i + 1 == isas.size();
      SCOPED_TRACE(emulated ? "emulated" : isa_name(isas[i]));
      AbaFramesRun<S> x(model, s, F);
      if (emulated) {
        run_emulated(kernels, table, ws, x, model.nq(), model.nv(), F);
      } else {
        batch_aba_frames(kernels, table, ws, x.with.q, x.with.v, x.tau, x.qdd, x.check,
                         x.with.poses, x.with.velocities, isas[i]);
        batch_aba(kernels, ws, x.with.q, x.with.v, x.tau, x.qdd_plain, x.check_plain, isas[i]);
        batch_frames(kernels, table, ws, x.frames_only.q, x.frames_only.v, x.frames_only.poses,
                     x.frames_only.velocities, isas[i]);
      }
      // the frames change nothing in the dynamics
      EXPECT_EQ(differing(x.qdd, x.qdd_plain), 0);
      EXPECT_EQ(differing(x.check, x.check_plain), 0);
      // the same pose loop over the same link transforms
      EXPECT_EQ(differing(x.with.poses, x.frames_only.poses), 0);
      // the velocities by the AB kernel's form of Eq. 17a: rounding apart
      EXPECT_LE(worst_velocity_gap(x.with.velocities, x.frames_only.velocities), tol);
      expect_matches_core(model, frames, s, x.with, tol);
      if (emulated) continue;
      // poses only: the same poses
      SoaBatch<S> poses(7 * F, s.size());
      batch_aba_frames(kernels, table, ws, x.with.q, x.with.v, x.tau, x.qdd, x.check, poses,
                       SoaView<S>{}, isas[i]);
      EXPECT_EQ(differing(poses, x.frames_only.poses), 0);
      EXPECT_EQ(differing(x.qdd, x.qdd_plain), 0);
    }
  }
}

TEST(SimdFrames, AbaFramesKeepsTheDynamicsAndMatchesTheFramesKernelDouble) {
  check_aba_frames<double>(1e-13);
}

TEST(SimdFrames, AbaFramesKeepsTheDynamicsAndMatchesTheFramesKernelFloat) {
  check_aba_frames<float>(1e-6);
}

Mat3<double> rotation_of(const VecX<double>& pose) {
  return Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]).toRotationMatrix();
}

// The velocities are the time derivative of the poses: along q(t) = q ⊕ t β,
//   ṗ = R v,  Ṙ = [R ω]× R   (ω, v in the frame's axes).
TEST(SimdFrames, VelocitiesAreTheDerivativeOfThePoses) {
  const double h = 1e-5;
  for (const NamedModel& m : test_models()) {
    if (m.n_links > 7) continue;
    SCOPED_TRACE(m.label);
    const Chain<double> model = with_offset_frames(m.model, kSeed);
    const std::vector<int> frames = all_frames(model);
    const int F = static_cast<int>(frames.size());
    const RowStates s = random_states(model, kStates, kSeed + 1);
    // rows: the states, then q ⊕ h β, then q ⊕ (−h) β
    RowStates shifted = s;
    for (int sign : {1, -1})
      for (int b = 0; b < s.size(); ++b) {
        VecX<double> q(model.nq());
        for (const Link<double>& l : model.links())
          integrate_configuration(l.joint, s.q[b].data() + l.joint.iq, s.v[b].data() + l.joint.iv,
                                  sign * h, q.data() + l.joint.iq);
        shifted.q.push_back(q);
        shifted.v.push_back(s.v[b]);
        shifted.u.push_back(s.u[b]);
      }
    const BatchModel<double> kernels(model);
    const BatchFrames<double> table(model, kernels, frames);
    BatchWorkspace<double> ws(kernels, table.staged_rows());
    Batch<double> x(model, shifted, F);
    batch_frames(kernels, table, ws, x.q, x.v, x.poses, x.velocities);
    double worst = 0;
    for (int b = 0; b < s.size(); ++b)
      for (int f = 0; f < F; ++f) {
        const VecX<double> pose = rows_of(x.poses, 7 * f, 7, b);
        const VecX<double> plus = rows_of(x.poses, 7 * f, 7, b + s.size());
        const VecX<double> minus = rows_of(x.poses, 7 * f, 7, b + 2 * s.size());
        const VecX<double> vel = rows_of(x.velocities, 6 * f, 6, b);
        const Mat3<double> R = rotation_of(pose);
        const Vec3<double> p_dot = (plus.head<3>() - minus.head<3>()) / (2 * h);
        // R(+h) R(−h)ᵀ ≈ I + 2h [ω_world]×
        const Mat3<double> W = rotation_of(plus) * rotation_of(minus).transpose();
        const Vec3<double> w_world =
            Vec3<double>(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / (4 * h);
        const double scale = 1 + vel.norm();
        worst = std::max({worst, (R * vel.tail<3>() - p_dot).cwiseAbs().maxCoeff() / scale,
                          (R * vel.head<3>() - w_world).cwiseAbs().maxCoeff() / scale});
      }
    EXPECT_LE(worst, 1e-8);
  }
}

TEST(SimdFrames, RefusesBadIndicesAndShapes) {
  const Chain<double> model = test_models().front().model;
  const BatchModel<double> kernels(model);
  const int n = static_cast<int>(model.frames().size());
  EXPECT_THROW(BatchFrames<double>(model, kernels, {n}), InputError);
  EXPECT_THROW(BatchFrames<double>(model, kernels, {-1}), InputError);
  const BatchFrames<double> table(model, kernels, {0});
  BatchWorkspace<double> small(kernels, 0);  // no staged rows
  BatchWorkspace<double> ws(kernels, table.staged_rows());
  SoaBatch<double> q(model.nq(), 5), v(model.nv(), 5), poses(7, 5), wrong(6, 5), q6(model.nq(), 6);
  EXPECT_THROW(batch_frames(kernels, table, ws, q, v, wrong, SoaView<double>{}), InputError);
  EXPECT_THROW(batch_frames(kernels, table, ws, q, v, poses, poses), InputError);
  EXPECT_THROW(batch_frames(kernels, table, ws, q6, v, poses, SoaView<double>{}), InputError);
  EXPECT_THROW(batch_frames(kernels, table, small, q, v, poses, SoaView<double>{}), InputError);
  EXPECT_NO_THROW(batch_frames(kernels, table, ws, q, v, poses, SoaView<double>{}));
  SoaBatch<double> tau(model.nv(), 5), qdd(model.nv(), 5), check(1, 5);
  EXPECT_THROW(
      batch_aba_frames(kernels, table, ws, q, v, tau, qdd, check, wrong, SoaView<double>{}),
      InputError);
  EXPECT_THROW(batch_aba_frames(kernels, table, ws, q, v, tau, qdd, SoaView<double>{}, poses,
                                SoaView<double>{}),
               InputError);
  EXPECT_THROW(batch_aba_frames(kernels, table, ws, q, v, q6, qdd, check, poses, SoaView<double>{}),
               InputError);
  BatchWorkspace<double> aba_only(kernels);  // the default staged rows: no room for the frames
  EXPECT_THROW(
      batch_aba_frames(kernels, table, aba_only, q, v, tau, qdd, check, poses, SoaView<double>{}),
      InputError);
  EXPECT_NO_THROW(
      batch_aba_frames(kernels, table, ws, q, v, tau, qdd, check, poses, SoaView<double>{}));
}

}  // namespace
}  // namespace soadyn::simd::test
