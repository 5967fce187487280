#pragma once
// Vocabulary types shared by every part of bdem.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <numbers>

namespace bdem {

/// A 3-vector of the library's scalar type (positions in m, velocities in m/s, forces in N).
template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;

/// Index of a particle in a System. 32 bits: a scene of 4e9 particles is out of reach anyway,
/// and halving the index width halves the memory traffic of neighbor lists.
using Index = std::uint32_t;

template <class S>
inline constexpr S pi = std::numbers::pi_v<S>;

/// Volume of a sphere of radius r (m^3).
template <class S>
constexpr S sphere_volume(S r) {
  return S(4) / S(3) * pi<S> * r * r * r;
}

/// Mass of a sphere of radius r (m) and density rho (kg/m^3), in kg.
template <class S>
constexpr S sphere_mass(S r, S rho) {
  return rho * sphere_volume(r);
}

}  // namespace bdem
