#pragma once
// Rigidity of a bonded body as a central-force network, and stress-free bonds that make it rigid.
//
// A bond (i, j) acts only along its axis u = (x_j - x_i) / |x_j - x_i|: to first order it resists
// the relative motion u . (v_j - v_i) and nothing else. The body's infinitesimal motions that no
// bond resists are the null space of the rigidity matrix R (one row per intact bond, -u^T at
// particle i and u^T at particle j, 3 N columns), the same as the null space of the bond
// stiffness matrix K = R^T diag(k) R. Six of them are the rigid-body motions (a body with three
// or more non-collinear particles); every other one is a floppy mode, a deformation of zero
// stiffness (Maxwell's count 3 N - 6 - B is only a lower bound: parts of a network can be
// over-braced while others stay floppy). In a stone cut from a packing the surface particles
// have few bonds, and such a stone flattens under a distributed load until unbonded particles of
// the same stone touch (docs/oedometer.md, "Why the lid lost contact").
//
// floppy_modes(): the dimension of the null space of R (rows of unit length) minus 6, from the
// eigenvalues of R^T R below `relative_tolerance` times the largest one (dense, O((3N)^3): meant
// for stones of up to a few thousand particles).
//
// add_rigidity_bonds(): candidate pairs are the unbonded pairs with centre distance
// d < (1 + max_gap) (r_i + r_j), taken in increasing d / (r_i + r_j) (the closest first, so the
// added bonds are as short as possible); a candidate is bonded if it removes a floppy mode, i.e.
// if its row has a component of at least `min_component` (of its length sqrt 2) along the
// current null space Z. Z is then replaced by its part orthogonal to that row (a Householder
// reflection in the null-space coordinates). Stops when only the six rigid-body modes are left
// or the candidates run out. The added bonds are stress free (rest length = d at the call), so
// they change the body's stiffness but not its initial state; stiffness, damping and strengths
// follow the rock's bond law from the radii (bond_body), they are breakable, and their group id
// is `group`. Deterministic: no random numbers, pairs in a fixed order.
#include <bdem/bond/bond_store.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

namespace bdem {

namespace detail {

/// R^T R of the intact bonds of `bonds` on `s` (rows of R of unit length).

template <class S, bool R, class B>
Eigen::MatrixXd rigidity_gram(const System<S, R>& s, const B& bonds) {
  const Eigen::Index n = Eigen::Index(3 * s.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (!bonds.alive[b]) continue;
    const Index i = bonds.i[b], j = bonds.j[b];
    Eigen::Vector3d u = (s.x[j] - s.x[i]).template cast<double>();
    const double d = u.norm();
    if (!(d > 0)) continue;
    u /= d;
    const Eigen::Matrix3d uu = u * u.transpose();
    G.block<3, 3>(3 * Eigen::Index(i), 3 * Eigen::Index(i)) += uu;
    G.block<3, 3>(3 * Eigen::Index(j), 3 * Eigen::Index(j)) += uu;
    G.block<3, 3>(3 * Eigen::Index(i), 3 * Eigen::Index(j)) -= uu;
    G.block<3, 3>(3 * Eigen::Index(j), 3 * Eigen::Index(i)) -= uu;
  }
  return G;
}

/// Orthonormal basis (columns) of the null space of R (rows of unit length), from R^T R.
template <class S, bool R, class B>
Eigen::MatrixXd rigidity_null_space(const System<S, R>& s, const B& bonds, double relative_tolerance) {
  const Eigen::MatrixXd G = rigidity_gram(s, bonds);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  if (es.info() != Eigen::Success) throw Error("rigidity analysis: the eigen solver did not converge");
  const Eigen::VectorXd& ev = es.eigenvalues();  // increasing
  const double top = ev.size() ? std::max(ev(ev.size() - 1), 0.0) : 0.0;
  Eigen::Index m = 0;
  while (m < ev.size() && ev(m) <= relative_tolerance * top) ++m;
  return es.eigenvectors().leftCols(m);
}

}  // namespace detail

struct RigidityReport {
  bool analysed = false;          ///< add_rigidity_bonds ran (else the counts below are not known)
  std::size_t floppy_before = 0;  ///< floppy modes (null space of R minus 6) before
  std::size_t floppy_after = 0;   ///< ... and after the added bonds
  std::size_t added = 0;          ///< stress-free bonds added
  std::size_t candidates = 0;     ///< unbonded pairs within the gap limit
  double max_added_gap = 0;       ///< largest d / (r_i + r_j) - 1 of an added bond
};

/// Floppy modes of the intact bonds of `bonds` on `s` (see the header comment).
template <class S, bool R, class B>
std::size_t floppy_modes(const System<S, R>& s, const B& bonds, double relative_tolerance = 1e-9) {
  require_range("relative_tolerance", relative_tolerance, 0.0, 1e-2, false, true);
  if (s.size() < 3) return 0;
  const Eigen::Index m = detail::rigidity_null_space(s, bonds, relative_tolerance).cols();
  return m > 6 ? std::size_t(m - 6) : 0;
}

/// Bond-law parameters of the added bonds, SI units (the rock's: k = E_b pi r_b^2 / (r_i + r_j),
/// c = 2 zeta sqrt(k m_eff), F = sigma pi r_b^2, r_b = (r_i + r_j) / 2).
struct RigidityBondLaw {
  double modulus = 0;               ///< E_b, Pa
  double damping_ratio = 0;         ///< zeta, >= 0
  double tensile_strength = 0;      ///< sigma_t, Pa
  double compressive_strength = 0;  ///< sigma_c, Pa
};

/// Adds stress-free bonds to `bonds` on `s` until the body is rigid or the candidates within
/// `max_gap` run out (see the header comment). Fills rest lengths of the existing bonds with
/// r_i + r_j if the store had none (their behaviour is unchanged). Does not finalize the store.
template <class S, bool R>
RigidityReport add_rigidity_bonds(const System<S, R>& s, BondStore<S>& bonds, const RigidityBondLaw& law, double max_gap,
                                  std::int32_t group = -1, double min_component = 1e-3, double relative_tolerance = 1e-9) {
  require_range("rigidity_max_gap", max_gap, 0.0, 10.0);
  require_range("rigidity_min_component", min_component, 0.0, 1.0, false, false);
  require_range("relative_tolerance", relative_tolerance, 0.0, 1e-2, false, true);
  require_positive("bond_modulus", law.modulus, "Pa");
  require_range("bond_damping_ratio", law.damping_ratio, 0.0, 1e3);
  require_positive("bond_tensile_strength", law.tensile_strength, "Pa");
  require_positive("bond_compressive_strength", law.compressive_strength, "Pa");
  RigidityReport rep;
  rep.analysed = true;
  const std::size_t n = s.size();
  if (n < 3) return rep;
  Eigen::MatrixXd Z = detail::rigidity_null_space(s, bonds, relative_tolerance);
  rep.floppy_before = Z.cols() > 6 ? std::size_t(Z.cols() - 6) : 0;
  rep.floppy_after = rep.floppy_before;
  if (rep.floppy_before == 0) return rep;

  // candidates: unbonded pairs within the gap, closest (relative to r_i + r_j) first
  std::vector<std::vector<Index>> partner(n);
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    partner[bonds.i[b]].push_back(bonds.j[b]);
    partner[bonds.j[b]].push_back(bonds.i[b]);
  }
  for (auto& p : partner) std::sort(p.begin(), p.end());
  std::vector<std::tuple<double, Index, Index>> cand;
  for (Index i = 0; i < Index(n); ++i)
    for (Index j = i + 1; j < Index(n); ++j) {
      const double rs = double(s.radius[i] + s.radius[j]);
      const double d = double((s.x[j] - s.x[i]).norm());
      if (d >= (1 + max_gap) * rs || !(d > 0)) continue;
      if (std::binary_search(partner[i].begin(), partner[i].end(), j)) continue;
      cand.emplace_back(d / rs, i, j);
    }
  std::sort(cand.begin(), cand.end());
  rep.candidates = cand.size();
  if (cand.empty()) return rep;

  if (bonds.rest_length.size() != bonds.size()) {
    bonds.rest_length.resize(bonds.size());
    for (std::size_t b = 0; b < bonds.size(); ++b) bonds.rest_length[b] = s.radius[bonds.i[b]] + s.radius[bonds.j[b]];
  }
  const double threshold = min_component * std::sqrt(2.0);
  for (const auto& [ratio, i, j] : cand) {
    if (Z.cols() <= 6) break;
    Eigen::Vector3d u = (s.x[j] - s.x[i]).template cast<double>();
    const double d = u.norm();
    u /= d;
    // w = Z^T row, row = -u at i, +u at j
    const Eigen::VectorXd w = Z.middleRows<3>(3 * Eigen::Index(j)).transpose() * u - Z.middleRows<3>(3 * Eigen::Index(i)).transpose() * u;
    const double wn = w.norm();
    if (wn < threshold) continue;
    // Householder H = I - 2 v v^T / v^T v with H w = +-|w| e_0: columns 1.. of Z H span the part
    // of the null space orthogonal to the row
    Eigen::VectorXd v = w;
    v(0) += (w(0) >= 0 ? wn : -wn);
    const double vv = v.squaredNorm();
    const Eigen::VectorXd Zv = Z * v;
    Eigen::MatrixXd ZH = Z - (2.0 / vv) * Zv * v.transpose();
    Z = ZH.rightCols(Z.cols() - 1);
    const double ri = double(s.radius[i]), rj = double(s.radius[j]), rb = 0.5 * (ri + rj), area = std::numbers::pi * rb * rb;
    const double k = law.modulus * area / (ri + rj);
    const double mi = double(s.mass[i]), mj = double(s.mass[j]);
    bonds.add(i, j, S(k), S(2 * law.damping_ratio * std::sqrt(k * mi * mj / (mi + mj))), S(law.tensile_strength * area),
              S(law.compressive_strength * area), true, group);
    bonds.rest_length.push_back(S(d));
    ++rep.added;
    rep.max_added_gap = std::max(rep.max_added_gap, ratio - 1);
  }
  // recounted from scratch (not from the updated basis), so rounding in the updates cannot hide a mode
  rep.floppy_after = floppy_modes(s, bonds, relative_tolerance);
  return rep;
}

}  // namespace bdem
