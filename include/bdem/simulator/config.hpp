#pragma once
// Named policy slots. A scene derives from DefaultConfig and overrides what it needs:
//
//   struct PackingConfig : bdem::DefaultConfig<double> {
//     using walls = bdem::NoWalls<double>;      // a periodic-free cloud: no wall phase at all
//     using body_force = bdem::NoBodyForce<double>;
//   };
//   bdem::Simulator<PackingConfig> sim(std::move(system), {.neighbor = bdem::VerletList<double>(skin),
//                                                          .contact = {k, e}});
#include <bdem/bond/bond_store.hpp>
#include <bdem/contact/linear_spring_dashpot.hpp>
#include <bdem/failure/failure_models.hpp>
#include <bdem/force/body_force.hpp>
#include <bdem/integrator/velocity_verlet.hpp>
#include <bdem/neighbor/verlet_list.hpp>
#include <bdem/wall/plane_walls.hpp>

namespace bdem {

template <class S>
struct DefaultConfig {
  using scalar = S;
  static constexpr bool rotation = false;     ///< the seed model is translational only
  using neighbor = VerletList<S>;           ///< or HalfVerletList<S> (faster), LinkedCells<S>, BruteForce<S>
  using contact = LinearSpringDashpot<S>;
  using integrator = VelocityVerlet<S>;
  using walls = PlaneWalls<S>;
  using body_force = Gravity<S>;
  using bonds = NoBonds;                      ///< BondStore<S> for a bonded granular solid
  using failure = NeverFails<S>;              ///< ThresholdFailure<S>, ProgressiveFailure<S>
};

}  // namespace bdem
