#pragma once
// A VTK snapshot of a System: positions as points; radius (m), velocity (m/s), force (N), mass
// (kg), id and material as point data, plus every named field the system carries.
#include <bdem/data/system.hpp>
#include <bdem/io/vtk.hpp>

namespace bdem::io {

template <class S, bool R>
VtkPointData snapshot(const System<S, R>& s) {
  VtkPointData d = VtkPointData::from(s.x);
  d.add_scalar("radius", s.radius);
  d.add_vector("velocity", s.v);
  d.add_vector("force", s.f);
  d.add_scalar("mass", s.mass);
  d.add_scalar("id", s.id);
  d.add_scalar("material", s.material);
  if constexpr (R) d.add_vector("angular_velocity", s.rot.omega);
  for (const auto& fld : s.fields) d.add_scalar(fld.name, fld.values);
  return d;
}

}  // namespace bdem::io
