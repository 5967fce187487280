#pragma once
// The particle store: a structure of arrays, one std::vector per field.
//
// Every field has one entry per particle, index i in [0, size()). Vector fields are
// std::vector<Vec3<S>> (x, y, z contiguous per particle): the force kernels read a particle's
// three components together, which measured faster than three separate component arrays.
// Rotation state exists only when the template flag asks for it: the seed model is
// translational only, so its systems carry no angular fields at all.
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace bdem {

/// Per-particle flag bits.
namespace flag {
inline constexpr std::uint8_t fixed = 1u << 0;   ///< not integrated (infinite mass)
inline constexpr std::uint8_t removed = 1u << 1; ///< escaped and taken out of the dynamics
}  // namespace flag

/// Angular state, present only in systems that ask for rotation.
template <class S>
struct RotationFields {
  std::vector<Vec3<S>> omega;      ///< angular velocity, rad/s
  std::vector<Vec3<S>> torque;     ///< torque, N m
  std::vector<S> inv_inertia;      ///< inverse moment of inertia of the sphere, 1/(kg m^2)
};
struct NoRotationFields {};

/// A named per-particle scalar field, written to VTK as point data.
template <class S>
struct ScalarField {
  std::string name;
  std::vector<S> values;
};

/// The particle store.
/// @tparam S scalar type (double or float)
/// @tparam Rotation whether angular velocity, torque and inertia are stored
template <class S, bool Rotation = false>
class System {
 public:
  using scalar = S;
  using vec3 = Vec3<S>;
  static constexpr bool has_rotation = Rotation;

  std::vector<vec3> x;           ///< position of the centre, m
  std::vector<vec3> v;           ///< velocity, m/s
  std::vector<vec3> f;           ///< total force of the current step, N
  std::vector<S> radius;         ///< radius, m
  std::vector<S> mass;           ///< mass, kg
  std::vector<S> inv_mass;       ///< 1 / mass, 1/kg (0 for fixed particles)
  std::vector<std::uint16_t> material;  ///< material id (index into the scene's material table)
  std::vector<std::uint8_t> flags;      ///< flag:: bits
  std::vector<Index> id;                ///< stable identity, kept if the store is reordered
  [[no_unique_address]] std::conditional_t<Rotation, RotationFields<S>, NoRotationFields> rot;
  std::vector<ScalarField<S>> fields;   ///< optional named fields a scene asks for

  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] bool empty() const { return x.empty(); }

  void reserve(std::size_t n) {
    x.reserve(n); v.reserve(n); f.reserve(n); radius.reserve(n); mass.reserve(n);
    inv_mass.reserve(n); material.reserve(n); flags.reserve(n); id.reserve(n);
    if constexpr (Rotation) {
      rot.omega.reserve(n); rot.torque.reserve(n); rot.inv_inertia.reserve(n);
    }
  }

  /// Adds a sphere of radius r (m) and density rho (kg/m^3) at position p (m) with velocity
  /// vel (m/s). Returns its index. Throws InvalidParameter for a non-positive or non-finite
  /// radius or density, or a non-finite position or velocity.
  Index add(const vec3& p, S r, S rho, const vec3& vel = vec3::Zero(), std::uint16_t mat = 0) {
    require_positive("radius", r, "m");
    require_positive("density", rho, "kg/m^3");
    if (!p.allFinite()) throw InvalidParameter("particle position must be finite");
    if (!vel.allFinite()) throw InvalidParameter("particle velocity must be finite");
    if (size() >= std::numeric_limits<Index>::max()) throw Error("too many particles for bdem::Index");
    const S m = sphere_mass(r, rho);
    const auto i = static_cast<Index>(size());
    x.push_back(p); v.push_back(vel); f.push_back(vec3::Zero());
    radius.push_back(r); mass.push_back(m); inv_mass.push_back(S(1) / m);
    material.push_back(mat); flags.push_back(0); id.push_back(i);
    if constexpr (Rotation) {
      rot.omega.push_back(vec3::Zero()); rot.torque.push_back(vec3::Zero());
      rot.inv_inertia.push_back(S(1) / (S(2) / S(5) * m * r * r));
    }
    for (auto& fld : fields) fld.values.push_back(S(0));
    return i;
  }

  /// Makes particle i immovable (its inverse mass becomes 0, the integrator skips it).
  void fix(Index i) { flags[i] |= flag::fixed; inv_mass[i] = S(0); v[i].setZero(); }

  /// Sets the radius of particle i (m), keeping its density: the mass scales with r^3.
  void set_radius(Index i, S r) {
    require_positive("radius", r, "m");
    const S s = r / radius[i];
    radius[i] = r;
    mass[i] *= s * s * s;
    if (!(flags[i] & flag::fixed)) inv_mass[i] = S(1) / mass[i];
    if constexpr (Rotation) rot.inv_inertia[i] = S(1) / (S(2) / S(5) * mass[i] * r * r);
  }

  /// Returns the field of that name, creating it (filled with 0) if absent.
  std::vector<S>& field(const std::string& name) {
    for (auto& fld : fields)
      if (fld.name == name) return fld.values;
    fields.push_back({name, std::vector<S>(size(), S(0))});
    return fields.back().values;
  }

  [[nodiscard]] S max_radius() const {
    S r = 0;
    for (S ri : radius) r = std::max(r, ri);
    return r;
  }
  [[nodiscard]] S min_radius() const {
    S r = std::numeric_limits<S>::max();
    for (S ri : radius) r = std::min(r, ri);
    return r;
  }
  /// Smallest mass of a particle that moves, kg (infinity if none moves).
  [[nodiscard]] S min_mobile_mass() const {
    S m = std::numeric_limits<S>::infinity();
    for (std::size_t i = 0; i < size(); ++i)
      if (inv_mass[i] > 0) m = std::min(m, mass[i]);
    return m;
  }
  [[nodiscard]] bool is_mobile(std::size_t i) const { return inv_mass[i] > S(0); }

  // ---- checkpoint hooks (core/state_hooks.hpp, io/checkpoint.hpp): every field, in order ----
  template <class W>
  void write_state(W& w) const {
    w.put(x); w.put(v); w.put(f); w.put(radius); w.put(mass); w.put(inv_mass);
    w.put(material); w.put(flags); w.put(id);
    if constexpr (Rotation) {
      w.put(rot.omega); w.put(rot.torque); w.put(rot.inv_inertia);
    }
    w.put(static_cast<std::uint64_t>(fields.size()));
    for (const auto& fld : fields) {
      w.put(fld.name);
      w.put(fld.values);
    }
  }
  template <class R>
  void read_state(R& r) {
    r.get(x); r.get(v); r.get(f); r.get(radius); r.get(mass); r.get(inv_mass);
    r.get(material); r.get(flags); r.get(id);
    if constexpr (Rotation) {
      r.get(rot.omega); r.get(rot.torque); r.get(rot.inv_inertia);
    }
    const auto nf = r.template get<std::uint64_t>();
    fields.clear();
    for (std::uint64_t k = 0; k < nf; ++k) {
      ScalarField<S> fld;
      r.get(fld.name);
      r.get(fld.values);
      fields.push_back(std::move(fld));
    }
    const std::size_t n = x.size();
    bool same = v.size() == n && f.size() == n && radius.size() == n && mass.size() == n && inv_mass.size() == n &&
                material.size() == n && flags.size() == n && id.size() == n;
    if constexpr (Rotation) same = same && rot.omega.size() == n && rot.torque.size() == n && rot.inv_inertia.size() == n;
    for (const auto& fld : fields) same = same && fld.values.size() == n;
    if (!same) throw Error("checkpoint: the particle arrays have different lengths (corrupted System section)");
  }
};

/// The same particles in a store with (Rotation = true) or without rotation fields: positions,
/// velocities, forces, radii, masses, flags, ids and named fields copied; a new angular state
/// starts at rest with zero torque and the inverse inertia 1 / (2/5 m r^2) of each sphere (a
/// fixed particle's spin is not integrated either way). Dropping rotation drops omega.
template <bool Rotation, class S, bool From>
[[nodiscard]] System<S, Rotation> with_rotation(const System<S, From>& s) {
  System<S, Rotation> out;
  out.x = s.x; out.v = s.v; out.f = s.f; out.radius = s.radius; out.mass = s.mass; out.inv_mass = s.inv_mass;
  out.material = s.material; out.flags = s.flags; out.id = s.id; out.fields = s.fields;
  if constexpr (Rotation) {
    if constexpr (From) {
      out.rot = s.rot;
    } else {
      const std::size_t n = s.size();
      out.rot.omega.assign(n, Vec3<S>::Zero());
      out.rot.torque.assign(n, Vec3<S>::Zero());
      out.rot.inv_inertia.resize(n);
      for (std::size_t i = 0; i < n; ++i) out.rot.inv_inertia[i] = S(1) / (S(2) / S(5) * s.mass[i] * s.radius[i] * s.radius[i]);
    }
  }
  return out;
}

}  // namespace bdem
