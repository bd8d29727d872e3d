// The mass matrix by inverse dynamics (Sec. III): the direct method (Eq. 23)
// and the symmetry-based method, beside the CRB method of core/crba.hpp.
//
// Both rest on one fact: with the chain at rest (a = b = 0) and no gravity
// (α(n+1) = 0), Newton–Euler (Eq. 17) maps joint accelerations to joint forces
// through the mass matrix alone, T̄ = 𝔐 β̇. The k-th column of 𝔐 is T̄ for the
// unit acceleration β̇ = e_k of Eq. 23.
//   direct     one O(𝔑) inverse dynamics per column: O(𝔑²) in all.
//   symmetric  for column k only the links outboard of joint k move, so the
//              inverse dynamics runs over that sub-chain (paper links k … 1)
//              and yields the column's rows of the outboard joints, the
//              paper's upper triangle; symmetry fills the rest. Still O(𝔑²),
//              with about half the work.
// Joint armature is included (it enters T̄ as armature·β̇).
//
// Storage runs base → tip (storage i = paper k = n − i), so the paper's upper
// triangle — rows of joints outboard of the column's joint — is the storage
// lower triangle. q: nq; mass_matrix: nv × nv (output, pre-sized), full
// symmetric. Allocates nothing.
#pragma once

#include <string_view>
#include <vector>

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// Eq. 17 at rest without gravity, T̄ = 𝔐 β̇, over the sub-chain of storage links
// first … n−1 (paper links n − first … 1) with the links inboard of it held
// still: α at the sub-chain's base is 0. Writes tau's entries of the sub-chain's
// joints only, and ws.alpha, ws.f. Needs update_joint_frames first. O(n − first).
template <typename S>
void rest_inverse_dynamics(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& qdd, int first,
                           VecOut<S> tau);

// Eq. 23: column c of 𝔐 is rest_inverse_dynamics(e_c) over the whole chain.
template <typename S>
void mass_matrix_direct(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                        MatOut<S> mass_matrix);

// Symmetry-based method: column c (joint of storage link i) from the sub-chain
// i … n−1 only; the entries above it are mirrored from earlier columns.
template <typename S>
void mass_matrix_symmetric(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                           MatOut<S> mass_matrix);

// The three mass-matrix routes, by name: crb | direct | symmetric.
enum class MassMatrixMethod {
  kCrb,        // composite rigid body, Eq. 28 (core/crba.hpp)
  kDirect,     // Eq. 23
  kSymmetric,  // symmetry-based
};

std::string_view mass_matrix_method_name(MassMatrixMethod method);
const std::vector<MassMatrixMethod>& all_mass_matrix_methods();
// Throws InputError listing the known names if `name` is not one.
MassMatrixMethod parse_mass_matrix_method(std::string_view name);

template <typename S>
void compute_mass_matrix(MassMatrixMethod method, const Chain<S>& model, Workspace<S>& ws,
                         const VecIn<S>& q, MatOut<S> mass_matrix);

}  // namespace soadyn
