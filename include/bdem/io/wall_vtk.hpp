#pragma once
// The walls of a scene as VTK polygons, to show them beside the particles in ParaView.
//
// A plane wall is infinite; it is drawn as its intersection with an axis-aligned box (a convex
// polygon of 3 to 6 vertices, counter-clockwise about the wall's normal, i.e. seen from the
// particles' side). The box is the caller's, or, by walls_vtk(walls, system), the particles'
// bounding box (centres +- radii) joined with every solid box wall and with the foot of its
// centre on every plane (so that every plane is drawn), widened on every side by
// `margin_fraction` x its largest side. A solid box wall (the sleeper) is drawn as its six faces,
// counter-clockwise seen from outside. Cell data per polygon: `wall` (the index in the walls,
// i.e. the order of the scene's summary), `normal_force_n` (N, the push along the wall's
// normal in the last step), `force_n` (N, vector) and `velocity_m_per_s` (m/s, vector).
#include "bdem/core/error.hpp"
#include "bdem/io/vtk.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace bdem::io {

/// The polygon where the plane through `point` (m) with normal `normal` (non-zero) cuts the box
/// [lo, hi] (m), counter-clockwise about `normal`; empty when the plane misses the box. A plane
/// on a face of the box gives that face.
inline std::vector<Eigen::Vector3d> plane_in_box(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                                                 const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    if (!point.allFinite() || !normal.allFinite() || !(normal.norm() > 0))
        throw Error("plane_in_box: the point and the normal must be finite, the normal non-zero");
    if (!lo.allFinite() || !hi.allFinite() || !(hi.array() >= lo.array()).all())
        throw Error("plane_in_box: the box [lo, hi] must be finite with hi >= lo on every axis");
    const Eigen::Vector3d n = normal.normalized();
    // a square in the plane covering the box's projection, clipped by the six faces
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const Eigen::Vector3d c0 = centre - n.dot(centre - point) * n;
    const double size = std::max((hi - lo).norm(), 1e-300);
    Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);  // u x v = n: counter-clockwise about n
    const double L = 2 * size + (c0 - centre).norm();
    std::vector<Eigen::Vector3d> poly{c0 - L * u - L * v, c0 + L * u - L * v, c0 + L * u + L * v, c0 - L * u + L * v};
    const double tol = 1e-12 * size;
    for (int axis = 0; axis < 3 && !poly.empty(); ++axis) {
        for (int side = 0; side < 2 && !poly.empty(); ++side) {
            // keep s(x) = sign (x_axis - bound) >= 0, a vertex within tol of the face counting as
            // inside (a plane on a face keeps the face); cuts at the exact face
            const double sign = side == 0 ? 1.0 : -1.0;
            const double bound = side == 0 ? lo[axis] : hi[axis];
            const auto s = [&](const Eigen::Vector3d& x) { return sign * (x[axis] - bound); };
            std::vector<Eigen::Vector3d> next;
            for (std::size_t k = 0; k < poly.size(); ++k) {
                const Eigen::Vector3d& a = poly[k];
                const Eigen::Vector3d& b = poly[(k + 1) % poly.size()];
                const double sa = s(a), sb = s(b);
                const bool ina = sa >= -tol, inb = sb >= -tol;
                if (ina) next.push_back(a);
                if (ina != inb) {
                    Eigen::Vector3d x = a + std::clamp(sa / (sa - sb), 0.0, 1.0) * (b - a);
                    x[axis] = bound;
                    next.push_back(x);
                }
            }
            poly = std::move(next);
        }
    }
    // drop repeated vertices (a cut through a corner of the box)
    std::vector<Eigen::Vector3d> out;
    for (const auto& x : poly)
        if (out.empty() || (x - out.back()).norm() > 1e-9 * size) out.push_back(x);
    while (out.size() > 1 && (out.front() - out.back()).norm() <= 1e-9 * size) out.pop_back();
    if (out.size() < 3) out.clear();
    return out;
}

/// The six faces of the box with centre `c` and half extents `h` (m), each counter-clockwise
/// seen from outside.
inline std::array<std::array<Eigen::Vector3d, 4>, 6> box_faces(const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
    std::array<std::array<Eigen::Vector3d, 4>, 6> faces;
    for (int axis = 0; axis < 3; ++axis) {
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;  // e_a1 x e_a2 = e_axis
        for (int side = 0; side < 2; ++side) {
            const double s = side == 0 ? -1.0 : 1.0;  // outward normal s e_axis
            const std::array<std::array<double, 2>, 4> corners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
            auto& f = faces[std::size_t(2 * axis + side)];
            for (int k = 0; k < 4; ++k) {
                // counter-clockwise about +e_axis; reversed for the face whose normal is -e_axis
                const auto& q = corners[std::size_t(s > 0 ? k : 3 - k)];
                Eigen::Vector3d x = c;
                x[axis] += s * h[axis];
                x[a1] += q[0] * h[a1];
                x[a2] += q[1] * h[a2];
                f[std::size_t(k)] = x;
            }
        }
    }
    return faces;
}

/// Every wall of `walls` (PlaneWalls or NoWalls) as polygons; planes cut by the box [lo, hi] (m).
template <class Walls>
VtkPolygonData walls_vtk(const Walls& walls, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    VtkPolygonData d;
    if constexpr (Walls::enabled) {
        std::vector<double> index, normal_force;
        std::vector<Eigen::Vector3d> force, velocity;
        for (std::size_t w = 0; w < walls.size(); ++w) {
            const auto& p = walls[w];
            const auto add = [&](std::span<const Eigen::Vector3d> poly) {
                d.add_polygon(poly);
                index.push_back(double(w));
                normal_force.push_back(double(p.normal_force()));
                force.push_back(p.force.template cast<double>());
                velocity.push_back(p.velocity.template cast<double>());
            };
            if (p.solid_box) {
                for (const auto& f : box_faces(p.point.template cast<double>(), p.half_extent.template cast<double>())) add(f);
            } else {
                const auto poly = plane_in_box(p.point.template cast<double>(), p.normal.template cast<double>(), lo, hi);
                if (!poly.empty()) add(poly);
            }
        }
        d.add_scalar("wall", index);
        d.add_scalar("normal_force_n", normal_force);
        d.add_vector("force_n", force);
        d.add_vector("velocity_m_per_s", velocity);
    }
    return d;
}

/// The same, the planes cut by the particles' bounding box (x +- r) joined with the solid box
/// walls and the foot of its centre on every plane, widened by `margin_fraction` (>= 0) x its largest side on every side.
template <class Walls, class Sys>
VtkPolygonData walls_vtk(const Walls& walls, const Sys& system, double margin_fraction = 0.05) {
    if (!(margin_fraction >= 0) || !std::isfinite(margin_fraction))
        throw_invalid("walls_vtk: margin_fraction", margin_fraction, ">= 0 and finite", "");
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                    hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < system.size(); ++i) {
        const Eigen::Vector3d x = system.x[i].template cast<double>();
        const double r = double(system.radius[i]);
        lo = lo.cwiseMin(x - Eigen::Vector3d::Constant(r));
        hi = hi.cwiseMax(x + Eigen::Vector3d::Constant(r));
    }
    if constexpr (Walls::enabled)
        for (std::size_t w = 0; w < walls.size(); ++w)
            if (walls[w].solid_box) {
                const Eigen::Vector3d c = walls[w].point.template cast<double>(), h = walls[w].half_extent.template cast<double>();
                lo = lo.cwiseMin(c - h);
                hi = hi.cwiseMax(c + h);
            }
    if (!lo.allFinite() || !hi.allFinite()) {  // no particles and no box: a unit box about the origin
        lo = Eigen::Vector3d::Constant(-0.5);
        hi = Eigen::Vector3d::Constant(0.5);
    }
    if constexpr (Walls::enabled) {  // reach every plane: join the foot of the box centre on it
        const Eigen::Vector3d centre = 0.5 * (lo + hi);
        for (std::size_t w = 0; w < walls.size(); ++w)
            if (!walls[w].solid_box) {
                const Eigen::Vector3d n = walls[w].normal.template cast<double>().normalized();
                const Eigen::Vector3d foot = centre - n.dot(centre - walls[w].point.template cast<double>()) * n;
                lo = lo.cwiseMin(foot);
                hi = hi.cwiseMax(foot);
            }
    }
    const double pad = margin_fraction * (hi - lo).maxCoeff();
    return walls_vtk(walls, Eigen::Vector3d(lo - Eigen::Vector3d::Constant(pad)), Eigen::Vector3d(hi + Eigen::Vector3d::Constant(pad)));
}

}  // namespace bdem::io
