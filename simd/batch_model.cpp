#include "simd/batch_model.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "core/fd_status.hpp"

namespace soadyn::simd {

namespace {

Mat3<double> rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Vec3<double>::UnitZ()).toRotationMatrix();
}
Mat3<double> rot_x(double angle) {
  return Eigen::AngleAxisd(angle, Vec3<double>::UnitX()).toRotationMatrix();
}

// A joint with an axis: after the alignment below its (last) axis is z, so
// its motion commutes with a rotation of its link frame about z and its
// velocity coordinates do not change under it: such a link can take its
// child's Rz(α) as a joint-angle offset (core/joint_motion.hpp JointOffset).
bool absorbs_z_rotation(JointType type) {
  return joint_traits(type).takes_axis;
}

// A_i: the rotation of link i's frame that makes its joint's (last) axis z.
Mat3<double> axis_alignment(const Joint<double>& j) {
  if (!absorbs_z_rotation(j.type)) return Mat3<double>::Identity();
  const Vec3<double> axis = j.traits().takes_axis2 ? j.axis2 : j.axis;
  if (axis == Vec3<double>::UnitZ()) return Mat3<double>::Identity();
  if (axis == -Vec3<double>::UnitZ()) return rot_x(M_PI);
  return Eigen::Quaterniond::FromTwoVectors(Vec3<double>::UnitZ(), axis).toRotationMatrix();
}

// The leading angle α of M = Rz(α) Rx(β) Rz(γ), chosen in [−π/2, π/2].
double leading_z_angle(const Mat3<double>& M) {
  if (M(0, 2) == 0 && M(1, 2) == 0) return 0;
  double alpha = std::atan2(M(0, 2), -M(1, 2));
  if (alpha > M_PI / 2) alpha -= M_PI;
  if (alpha < -M_PI / 2) alpha += M_PI;
  return alpha;
}

constexpr std::size_t kMaxLaneBytes = 64;  // one AVX-512 register

template <typename S>
void store(const Vec3<double>& x, S (&out)[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<S>(x[k]);
}

}  // namespace

template <typename S>
BatchModel<S>::BatchModel(const Chain<double>& chain)
    : name_(chain.name()),
      nq_(chain.nq()),
      nv_(chain.nv()),
      links_(static_cast<std::size_t>(chain.n_links())) {
  const int n = chain.n_links();
  std::vector<Mat3<double>> A(static_cast<std::size_t>(n));  // axis alignments
  std::vector<Mat3<double>> R_tree(static_cast<std::size_t>(n));
  std::vector<Vec3<double>> p_tree(static_cast<std::size_t>(n));
  std::vector<double> alpha(static_cast<std::size_t>(n) + 1,
                            0.0);  // α_i moved into link i−1's frame
  for (int i = 0; i < n; ++i) {
    const Link<double>& l = chain.link(i);
    A[i] = axis_alignment(l.joint);
    const Mat3<double> A_parent = i == 0 ? Mat3<double>::Identity() : A[i - 1];
    const Mat3<double> M = A_parent.transpose() * l.X_tree.R * A[i];
    const bool parent_absorbs = i == 0 || absorbs_z_rotation(chain.link(i - 1).joint.type);
    alpha[i] = parent_absorbs ? leading_z_angle(M) : 0.0;
    R_tree[i] = rot_z(alpha[i]).transpose() * M;
    p_tree[i] = rot_z(alpha[i]).transpose() * A_parent.transpose() * l.X_tree.p;
  }
  const Vec3<double> g = rot_z(alpha[0]).transpose() * chain.gravity();
  store(g, gravity_);
  axes_.push_back(rot_z(alpha[0]));

  int record = 0;
  for (int i = 0; i < n; ++i) {
    const Link<double>& l = chain.link(i);
    const Joint<double>& j = l.joint;
    LinkConstants<S>& L = links_[static_cast<std::size_t>(i)];
    L = LinkConstants<S>{};
    L.joint = j.type;
    L.iq = j.iq;
    L.iv = j.iv;
    L.nv = j.nv;
    // The tree rotation as Rx(β) Rz(γ) (α was moved to the parent above).
    const Mat3<double>& M = R_tree[i];
    const double beta = std::atan2(-M(1, 2), M(2, 2));
    const double gamma = std::atan2(-M(0, 1), M(0, 0));
    const bool factored = (rot_x(beta) * rot_z(gamma) - M).cwiseAbs().maxCoeff() < 1e-13;
    const bool parent_absorbs = i == 0 || absorbs_z_rotation(chain.link(i - 1).joint.type);
    L.fast = j.traits().is_one_dof() && parent_absorbs && factored;
    const double offset = (L.fast ? gamma : 0.0) + alpha[i + 1];
    L.angle_offset = static_cast<S>(offset);
    L.cos_offset = static_cast<S>(std::cos(offset));
    L.sin_offset = static_cast<S>(std::sin(offset));
    L.cos_beta = static_cast<S>(std::cos(beta));
    L.sin_beta = static_cast<S>(std::sin(beta));
    const Mat3<double> R_full = L.fast ? rot_x(beta) : M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) L.R_tree[3 * r + c] = static_cast<S>(R_full(r, c));
    store(p_tree[i], L.p_tree);
    store(rot_x(beta).transpose() * p_tree[i], L.l_x);
    store(A[i].transpose() * j.axis, L.axis1);
    // The inertia in the final link frame C_i = A_i Rz(α_{i+1}).
    const Mat3<double> C = A[i] * rot_z(alpha[i + 1]);
    axes_.push_back(C);
    RigidInertia<double> body{l.inertia.mass, C.transpose() * l.inertia.com,
                              C.transpose() * l.inertia.I_com * C};
    L.mass = static_cast<S>(body.mass);
    store(body.mass * body.com, L.mc);
    const Mat3<double> I_O = body.I_origin();
    const int sym[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    for (int k = 0; k < 6; ++k) L.I_O[k] = static_cast<S>(I_O(sym[k][0], sym[k][1]));
    for (int k = 0; k < j.nv; ++k) L.armature[k] = static_cast<S>(chain.armature()[j.iv + k]);
    // The accuracy check's constants of the link itself (kernel_model.hpp)
    L.second_moment = static_cast<S>(l.inertia.mass * l.inertia.com.squaredNorm());
    L.p_squared = static_cast<S>(p_tree[i].squaredNorm());
    L.bound_w = static_cast<S>(2 * j.traits().trace_factor);
    L.record = record;
    record += L.fast ? kFastRecordSlots : kGeneralRecordSlots;
    joint_names_.push_back(l.joint_name);
    link_names_.push_back(l.name);
  }
  record_slots_ = record;
  // tip-to-base: the mass and rotational-inertia trace outboard of each joint
  double mass = 0, trace = 0;
  for (int i = n - 1; i >= 0; --i) {
    const Joint<double>& j = chain.link(i).joint;
    mass += chain.link(i).inertia.mass;
    trace += chain.link(i).inertia.I_com.trace();
    LinkConstants<S>& L = links_[static_cast<std::size_t>(i)];
    L.outboard_mass = static_cast<S>(mass);
    L.bound_constant =
        static_cast<S>(j.traits().trace_factor * trace + j.traits().mass_factor * mass +
                       chain.armature().segment(j.iv, j.nv).maxCoeff());
  }
}

template <typename S>
int BatchModel<S>::fast_links() const {
  int count = 0;
  for (const LinkConstants<S>& L : links_) count += L.fast ? 1 : 0;
  return count;
}

template <typename S>
KernelModel<S> BatchModel<S>::kernel_model() const {
  KernelModel<S> m{};
  m.n_links = n_links();
  m.nq = nq_;
  m.nv = nv_;
  m.links = links_.data();
  for (int k = 0; k < 3; ++k) m.gravity[k] = gravity_[k];
  m.record_slots = record_slots_;
  m.tiny_ratio = static_cast<S>(kKernelCheckSafety * tiny_joint_inertia_ratio<S>());
  return m;
}

template <typename S>
std::size_t BatchModel<S>::record_bytes() const {
  return kMaxLaneBytes * static_cast<std::size_t>(record_slots_);
}

template class BatchModel<float>;
template class BatchModel<double>;

}  // namespace soadyn::simd
