#pragma once
// Bonds that also resist shear (beyond the seed, whose bonds are central): each bond of a
// BondStore gets a tangential spring and dashpot at its contact point, and breaks in shear by a
// Mohr-Coulomb criterion.
//
//   contact point   c = x_j + r_j / (r_i + r_j) (x_i - x_j)   (on the line of centres, dividing it
//                   in the ratio of the radii; the same point seen from both particles, so the
//                   bond's forces and torques conserve angular momentum exactly, also across a gap)
//   arms            a_i = c - x_i, a_j = c - x_j
//   slip velocity   v_t = tangential part of (v_i + w_i x a_i) - (v_j + w_j x a_j)
//   elongation      xi: turned into the current tangent plane (its length kept), then xi += v_t dt
//   force on i      F_t = -k_t xi - c_t v_t  (on j: -F_t), torques a_i x F_t and a_j x (-F_t)
//   shear failure   |k_t xi| > C f + mu_b max(F_n, 0)   (F_n the normal spring force, > 0 in
//                   compression; f the failure model's strength factor, which weakens the
//                   cohesion C as it weakens the tensile and compressive strengths)
//
// The normal part, the tensile and compressive criteria and everything else are those of
// BondStore. k_t = ratio k and c_t = ratio c: the damping is proportional to the stiffness
// (c_t / k_t = c / k), as for the normal springs alone, so the damping matrix stays a multiple
// of the stiffness matrix and each mode of the network is damped in proportion to its
// frequency (the guard's damping ratio, see Simulator::critical_time_step, covers the tangential
// mode of each bond). C = cohesion_ratio x the bond's tensile strength (a stress over pi r_b^2 like the
// tensile strength, so it scales with the particle size the same way). A Simulator with these
// bonds needs `rotation = true` (the torques spin the spheres).
#include <bdem/bond/bond_store.hpp>
#include <bdem/core/error.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace bdem {

template <class S>
class ShearBondStore : public BondStore<S> {
 public:
  using base = BondStore<S>;
  using vec3 = Vec3<S>;
  static constexpr bool shear = true;

  std::vector<S> shear_stiffness;  ///< k_t, N/m
  std::vector<S> shear_damping;    ///< c_t, N s/m
  std::vector<S> cohesion;         ///< C, N (> 0), undamaged
  std::vector<S> friction;         ///< mu_b = tan(phi_b) of the bond's shear criterion, >= 0
  std::vector<vec3> elongation;    ///< xi, m: displacement of i's contact point relative to j's, tangential

  ShearBondStore() = default;
  /// Every bond of `bonds` with k_t = stiffness_ratio k (ratio in [0, 10]; 0: a central bond
  /// that never breaks by the shear criterion), c_t = stiffness_ratio c, cohesion
  /// cohesion_ratio x tensile strength (> 0) and bond friction mu_b >= 0.
  ShearBondStore(base bonds, S stiffness_ratio, S cohesion_ratio, S bond_friction) : base(std::move(bonds)) {
    require_range("bond_shear_stiffness_ratio", double(stiffness_ratio), 0.0, 10.0);
    require_range("bond_cohesion_ratio", double(cohesion_ratio), 0.0, 1e6, false, true);
    require_range("bond_friction", double(bond_friction), 0.0, 100.0);
    const std::size_t n = this->size();
    shear_stiffness.resize(n);
    shear_damping.resize(n);
    cohesion.resize(n);
    friction.assign(n, bond_friction);
    elongation.assign(n, vec3::Zero());
    for (std::size_t b = 0; b < n; ++b) {
      shear_stiffness[b] = stiffness_ratio * this->stiffness[b];
      shear_damping[b] = stiffness_ratio * this->damping[b];
      cohesion[b] = cohesion_ratio * this->tensile_strength[b];
    }
  }

  /// As BondStore::finalize, and checks that every bond has its shear properties.
  void finalize(std::size_t n) {
    const std::size_t m = this->size();
    if (shear_stiffness.size() != m || shear_damping.size() != m || cohesion.size() != m || friction.size() != m)
      throw InvalidParameter("ShearBondStore: " + std::to_string(m) + " bonds but shear properties for " +
                             std::to_string(shear_stiffness.size()) + " (build it from a finished BondStore)");
    if (elongation.size() != m) elongation.assign(m, vec3::Zero());
    base::finalize(n);
  }

  /// As BondStore::remap_particles; a bond whose endpoints swap order turns its elongation over.
  std::vector<std::size_t> remap_particles(const std::vector<Index>& new_of_old) {
    const std::size_t n = this->size();
    std::vector<std::uint8_t> swapped(n, 0);
    for (std::size_t b = 0; b < n; ++b)
      if (this->i[b] < new_of_old.size() && this->j[b] < new_of_old.size())
        swapped[b] = new_of_old[this->i[b]] > new_of_old[this->j[b]] ? 1 : 0;
    if (elongation.size() == n)
      for (std::size_t b = 0; b < n; ++b)
        if (swapped[b]) elongation[b] = -elongation[b];
    const std::vector<std::size_t> order = base::remap_particles(new_of_old);
    auto apply = [&](auto& v) {
      if (v.size() != n) return;
      std::remove_reference_t<decltype(v)> out;
      out.reserve(n);
      for (std::size_t b : order) out.push_back(v[b]);
      v = std::move(out);
    };
    apply(shear_stiffness); apply(shear_damping); apply(cohesion); apply(friction); apply(elongation);
    return order;
  }

  // ---- checkpoint hooks: the BondStore's state, then the shear properties and elongations ----
  template <class W>
  void write_state(W& w) const {
    base::write_state(w);
    w.put(shear_stiffness); w.put(shear_damping); w.put(cohesion); w.put(friction); w.put(elongation);
  }
  template <class R>
  void read_state(R& r) {
    base::read_state(r);
    r.get(shear_stiffness); r.get(shear_damping); r.get(cohesion); r.get(friction); r.get(elongation);
    const std::size_t n = this->size();
    if (shear_stiffness.size() != n || shear_damping.size() != n || cohesion.size() != n || friction.size() != n ||
        elongation.size() != n)
      throw Error("checkpoint: the shear bond arrays do not match the bond count (corrupted bonds section)");
  }
};

}  // namespace bdem
