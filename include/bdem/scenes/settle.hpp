#pragma once
// Scene: polydisperse spheres poured into a closed box under gravity and settled.
//
// The particles start on a jittered simple cubic lattice (spacing = lattice_spacing x the
// largest diameter) filling a box whose square footprint is sized so that the settled bed is
// about as high as it is wide; they fall under gravity, collide with the linear
// spring-dashpot law and come to rest. The run stops when the kinetic energy falls below
// `rest_tolerance` x N m_mean g d_mean (after the bed had time to form) or at max_time.
#include <bdem/core/error.hpp>
#include <bdem/data/system.hpp>
#include <bdem/wall/plane_walls.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace bdem::scenes {

struct SettleParams {
  std::size_t particles = 5000;     ///< number of spheres
  double radius_min = 0.8e-3;       ///< m
  double radius_max = 1.2e-3;       ///< m (radii uniform in [min, max])
  double density = 2650;            ///< kg/m^3
  double stiffness = 1e5;           ///< particle-particle spring, N/m
  double restitution = 0.5;         ///< particle-particle, in (0, 1]
  double wall_stiffness = 0;        ///< N/m; 0 = same as stiffness
  double wall_restitution = 0;      ///< in (0, 1]; 0 = same as restitution
  double lattice_spacing = 1.1;     ///< initial centre spacing / largest diameter, >= 1
  double bed_aspect = 1.0;          ///< expected settled bed height / box width
  double solid_fraction_guess = 0.6;///< used only to size the box
  double gravity = 9.81;            ///< m/s^2, along -z
  double initial_speed = 0.0;       ///< m/s, random initial velocity magnitude (uniform up to this)

  void validate() const {
    if (particles < 1) throw_invalid("particles", double(particles), ">= 1");
    require_positive("radius_min", radius_min, "m");
    require_positive("radius_max", radius_max, "m");
    if (radius_max < radius_min) throw_invalid("radius_max", radius_max, ">= radius_min", "m");
    require_positive("density", density, "kg/m^3");
    require_positive("stiffness", stiffness, "N/m");
    require_range("restitution", restitution, 0.0, 1.0, false, true);
    if (wall_stiffness != 0) require_positive("wall_stiffness", wall_stiffness, "N/m");
    if (wall_restitution != 0) require_range("wall_restitution", wall_restitution, 0.0, 1.0, false, true);
    require_range("lattice_spacing", lattice_spacing, 1.0, 100.0);
    require_positive("bed_aspect", bed_aspect);
    require_range("solid_fraction_guess", solid_fraction_guess, 0.05, 0.74);
    require_range("gravity", gravity, 0.0, 1e4, true, true, "m/s^2");
    require_range("initial_speed", initial_speed, 0.0, 1e3, true, true, "m/s");
  }
};

/// Box and particles of the settle scene.
template <class S, bool Rot = false>
struct SettleSetup {
  System<S, Rot> system;
  PlaneWalls<S> walls;
  Vec3<S> box_lo, box_hi;  ///< m
};

template <class S, bool Rot = false>
SettleSetup<S, Rot> make_settle(const SettleParams& p, std::mt19937_64& rng) {
  p.validate();
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double rmean = 0.5 * (p.radius_min + p.radius_max);
  // mean of r^3 for r uniform in [a, b]: (b^4 - a^4) / (4 (b - a)), or a^3 when a == b
  const double a = p.radius_min, b = p.radius_max;
  const double r3 = b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a;
  const double solids = double(p.particles) * 4.0 / 3.0 * std::numbers::pi * r3;
  const double width = std::cbrt(solids / p.solid_fraction_guess / p.bed_aspect);
  const double pitch = 2 * p.radius_max * p.lattice_spacing;
  const auto per_row = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(width / pitch)));
  const double box_w = std::max(width, pitch * double(per_row));
  const std::size_t layers = (p.particles + per_row * per_row - 1) / (per_row * per_row);
  const double box_h = pitch * double(layers) + 2 * p.radius_max;
  SettleSetup<S, Rot> out;
  out.box_lo = Vec3<S>::Zero();
  out.box_hi = Vec3<S>(S(box_w), S(box_w), S(box_h));
  out.system.reserve(p.particles);
  const double jitter = 0.5 * (pitch - 2 * p.radius_max);  // keeps the start free of overlaps
  const double margin = 0.5 * (box_w - pitch * double(per_row));
  std::size_t placed = 0;
  for (std::size_t k = 0; k < layers && placed < p.particles; ++k)
    for (std::size_t jy = 0; jy < per_row && placed < p.particles; ++jy)
      for (std::size_t ix = 0; ix < per_row && placed < p.particles; ++ix, ++placed) {
        const double r = p.radius_min + (p.radius_max - p.radius_min) * uni(rng);
        Vec3<S> c(S(margin + pitch * (ix + 0.5) + jitter * (2 * uni(rng) - 1)),
                  S(margin + pitch * (jy + 0.5) + jitter * (2 * uni(rng) - 1)),
                  S(p.radius_max + pitch * (k + 0.5) + jitter * (2 * uni(rng) - 1)));
        Vec3<S> vel = Vec3<S>::Zero();
        if (p.initial_speed > 0) {
          Vec3<S> dir;
          do dir = Vec3<S>(S(2 * uni(rng) - 1), S(2 * uni(rng) - 1), S(2 * uni(rng) - 1));
          while (dir.squaredNorm() > 1 || dir.squaredNorm() < 1e-6);
          vel = dir.normalized() * S(p.initial_speed * uni(rng));
        }
        out.system.add(c, S(r), S(p.density), vel);
      }
  const double kw = p.wall_stiffness > 0 ? p.wall_stiffness : p.stiffness;
  const double ew = p.wall_restitution > 0 ? p.wall_restitution : p.restitution;
  out.walls.add_box(out.box_lo, out.box_hi, S(kw), S(ew));
  (void)rmean;
  return out;
}

/// Solid fraction of the bed, estimated in an interior region that stays two largest
/// diameters away from the side walls, the floor and the top of the bed (sphere volumes
/// counted by centre). Returns 0 if the region is empty.
template <class Sys, class V>
double interior_solid_fraction(const Sys& s, const V& lo, const V& hi) {
  const double d = 2.0 * double(s.max_radius());
  double top = lo.z();
  for (std::size_t i = 0; i < s.size(); ++i) top = std::max(top, double(s.x[i].z() + s.radius[i]));
  const double x0 = lo.x() + 2 * d, x1 = hi.x() - 2 * d, y0 = lo.y() + 2 * d, y1 = hi.y() - 2 * d;
  const double z0 = lo.z() + 2 * d, z1 = top - 2 * d;
  if (!(x1 > x0 && y1 > y0 && z1 > z0)) return 0.0;
  double vol = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& c = s.x[i];
    if (c.x() > x0 && c.x() < x1 && c.y() > y0 && c.y() < y1 && c.z() > z0 && c.z() < z1)
      vol += sphere_volume(double(s.radius[i]));
  }
  return vol / ((x1 - x0) * (y1 - y0) * (z1 - z0));
}

}  // namespace bdem::scenes
