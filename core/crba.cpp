#include "core/crba.hpp"

#include <type_traits>

#include "core/error.hpp"
#include "core/inertia_parameters.hpp"
#include "core/kinematics.hpp"

namespace soadyn {

template <typename S>
void composite_inertias(const Chain<S>& model, Workspace<S>& ws) {
  const int n = model.n_links();
  // tip-to-base (paper: k = 1 … n), R(0) = 0
  for (int i = n - 1; i >= 0; --i) {
    ws.R[i] = model.link(i).M;
    if (i + 1 < n) ws.R[i] += ws.X[i + 1].inertia_to_parent(ws.R[i + 1]);
  }
}

namespace {

// Float and double carry the columns of Eq. 28 in the base frame's axes;
// long double in each link's own (see the NOTE in crba()).
template <typename S>
constexpr bool kBaseAxes = !std::is_same_v<S, long double>;

// A column X(k) of Eq. 28, a spatial force [N; F], as six scalars.
template <typename S>
struct Column {
  S N[3], F[3];
};

template <typename S>
Column<S> column_of(const Vec6<S>& x) {
  return {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}};
}

// X ← φ(k+1, k) X (Eq. 4) for the transform (R, p) of link k in link k+1:
// F ← R F, N ← R N + p × F (30 operations).
template <typename S>
[[gnu::always_inline]] inline void force_to_parent(const Transform<S>& X, Column<S>& x) {
  const Mat3<S>& R = X.R;
  const Vec3<S>& p = X.p;
  S F[3], N[3];
  for (int r = 0; r < 3; ++r) {
    F[r] = R(r, 0) * x.F[0] + R(r, 1) * x.F[1] + R(r, 2) * x.F[2];
    N[r] = R(r, 0) * x.N[0] + R(r, 1) * x.N[1] + R(r, 2) * x.N[2];
  }
  x.N[0] = N[0] + (p[1] * F[2] - p[2] * F[1]);
  x.N[1] = N[1] + (p[2] * F[0] - p[0] * F[2]);
  x.N[2] = N[2] + (p[0] * F[1] - p[1] * F[0]);
  x.F[0] = F[0];
  x.F[1] = F[1];
  x.F[2] = F[2];
}

// The same φ(k+1, k) X with X in the base frame's axes, where only the
// moment changes: N ← N + l × F, l the offset of link k from link k+1 in
// those axes (9 operations).
template <typename S>
[[gnu::always_inline]] inline void shift_to_parent(const Vec3<S>& l, Column<S>& x) {
  x.N[0] += l[1] * x.F[2] - l[2] * x.F[1];
  x.N[1] += l[2] * x.F[0] - l[0] * x.F[2];
  x.N[2] += l[0] * x.F[1] - l[1] * x.F[0];
}

// R X for both halves of X.
template <typename S>
Column<S> rotated(const Mat3<S>& R, const Column<S>& x) {
  Column<S> y;
  for (int r = 0; r < 3; ++r) {
    y.N[r] = R(r, 0) * x.N[0] + R(r, 1) * x.N[1] + R(r, 2) * x.N[2];
    y.F[r] = R(r, 0) * x.F[0] + R(r, 1) * x.F[1] + R(r, 2) * x.F[2];
  }
  return y;
}

// h X for a column h of a joint matrix H*(j) (in X's axes): h_ω·N of a
// revolute joint, h_v·F of a prismatic one (H* = [a; 0] or [0; a]), the
// 6-dot otherwise.
template <typename S>
[[gnu::always_inline]] inline S joint_row(JointType type, const S* h, const Column<S>& x) {
  if (type == JointType::kRevolute) return h[0] * x.N[0] + h[1] * x.N[1] + h[2] * x.N[2];
  if (type == JointType::kPrismatic) return h[3] * x.F[0] + h[4] * x.F[1] + h[5] * x.F[2];
  return h[0] * x.N[0] + h[1] * x.N[1] + h[2] * x.N[2] + h[3] * x.F[0] + h[4] * x.F[1] +
         h[5] * x.F[2];
}

// base-to-tip (paper: k = n … 1): each link's pose in the base frame (as
// forward_kinematics), its offset l(k+1, k) and its H*(k) in the base axes.
template <typename S>
void base_axes_frames(const Chain<S>& model, Workspace<S>& ws) {
  for (int i = 0; i < model.n_links(); ++i) {
    const Transform<S>& X = ws.X[i];
    if (i == 0) {
      ws.l_base[0] = X.p;
      ws.X_world[0] = X;
    } else {
      const Transform<S>& parent = ws.X_world[i - 1];
      ws.l_base[i] = parent.R * X.p;
      ws.X_world[i] = {parent.R * X.R, parent.p + ws.l_base[i]};
    }
    const Mat3<S>& R = ws.X_world[i].R;
    const JointType type = model.link(i).joint.type;
    const Vec3<S>& a = model.link(i).joint.axis;
    // H* = [a; 0] (revolute) or [0; a] (prismatic): one rotation
    if (type == JointType::kRevolute) {
      ws.H_base[i] = spatial<S>(R * a, Vec3<S>::Zero());
    } else if (type == JointType::kPrismatic) {
      ws.H_base[i] = spatial<S>(Vec3<S>::Zero(), R * a);
    } else {
      ws.H_base[i].resize(6, ws.H[i].cols());
      for (Eigen::Index c = 0; c < ws.H[i].cols(); ++c) {
        ws.H_base[i].col(c).template head<3>() = R * ws.H[i].col(c).template head<3>();
        ws.H_base[i].col(c).template tail<3>() = R * ws.H[i].col(c).template tail<3>();
      }
    }
  }
}

}  // namespace

template <typename S>
void crba(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, MatOut<S> mass_matrix) {
  check_vector<S>(q, model.nq(), "q");
  if (mass_matrix.rows() != model.nv() || mass_matrix.cols() != model.nv())
    throw InputError("mass_matrix must be " + std::to_string(model.nv()) + " x " +
                     std::to_string(model.nv()));
  update_joint_frames(model, ws, q);
  if constexpr (kBaseAxes<S>) base_axes_frames(model, ws);
  const int n = model.n_links();
  // tip-to-base (paper: k = 1 … n), R(0) = 0
  InertiaParameters<S> R;
  for (int i = n - 1; i >= 0; --i) {
    // Eq. 25: R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k), on the 10 parameters.
    // NOTE(deviation): that form, and carrying X in the base axes below, take
    // the rotations of φ as orthogonal (m R Rᵀ = m I, Rᵀ = R⁻¹) and M(k) as
    // symmetric. A model read in double and cast to long double has both only
    // to 1e-16, which long double resolves: there the dense congruence and
    // each link's own axes keep 𝔐 equal to the other long double routes
    // (rnea, aba) to long double rounding. Float and double cannot see it.
    if constexpr (kBaseAxes<S>) {
      const auto M = InertiaParameters<S>::from_matrix(model.link(i).M);
      if (i + 1 < n) {
        R = R.to_parent(ws.X[i + 1]);
        R += M;
      } else {
        R = M;
      }
      R.to_matrix(ws.R[i]);
    } else {
      ws.R[i] = model.link(i).M;
      if (i + 1 < n) ws.R[i] += ws.X[i + 1].inertia_to_parent(ws.R[i + 1]);
    }
    // Eq. 28, for each column c of H*(k): X(k) = R(k) H*(k) e_c, 𝔐(k, k) = H(k) X(k);
    // then towards the base X(j) = φ(j, j−1) X(j−1) and 𝔐(j, k) = H(j) X(j). Rows
    // j < i are the upper triangle, mirrored below.
    const Joint<S>& ji = model.link(i).joint;
    for (int c = 0; c < ji.nv; ++c) {
      const Eigen::Index col = ji.iv + c;
      Column<S> X = column_of<S>(ws.R[i] * ws.H[i].col(c));
      for (int r = 0; r <= c; ++r)
        mass_matrix(ji.iv + r, col) = joint_row(ji.type, ws.H[i].col(r).data(), X);
      if constexpr (kBaseAxes<S>) {
        X = rotated(ws.X_world[i].R, X);
        for (int j = i - 1; j >= 0; --j) {
          const Joint<S>& jj = model.link(j).joint;
          shift_to_parent(ws.l_base[j + 1], X);
          for (int r = 0; r < jj.nv; ++r)
            mass_matrix(jj.iv + r, col) = joint_row(jj.type, ws.H_base[j].col(r).data(), X);
        }
      } else {
        for (int j = i - 1; j >= 0; --j) {
          const Joint<S>& jj = model.link(j).joint;
          force_to_parent(ws.X[j + 1], X);
          for (int r = 0; r < jj.nv; ++r)
            mass_matrix(jj.iv + r, col) = joint_row(jj.type, ws.H[j].col(r).data(), X);
        }
      }
    }
  }
  const Eigen::Index nv = model.nv();
  for (Eigen::Index c = 0; c < nv; ++c) {
    for (Eigen::Index r = 0; r < c; ++r) mass_matrix(c, r) = mass_matrix(r, c);
    mass_matrix(c, c) += model.armature()[c];
  }
}

#define SOADYN_INSTANTIATE(S)                                       \
  template void composite_inertias(const Chain<S>&, Workspace<S>&); \
  template void crba(const Chain<S>&, Workspace<S>&, const VecIn<S>&, MatOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
