// The NDEBUG trap (see libspine/simulation/simbody_guard.h): Debian's Simbody
// 3.7 changes class layout with NDEBUG. This translation unit includes
// Simbody with the project's compile flags; if -DNDEBUG crept back into them,
// the guard stops the build, and without the guard realizeTopology() below
// crashes (seen with Release flags).
#include "simulation/internal/simbody_guard.h"
// (guard first)
#include <Simbody.h>
#include <gtest/gtest.h>

TEST(NdebugTrap, ProjectFlagsDoNotDefineNdebug) {
#ifdef NDEBUG
  FAIL() << "NDEBUG is defined in a Simbody translation unit";
#endif
  SUCCEED();
}

TEST(NdebugTrap, RealizeTopologyAndDynamicsOfAChain) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::Gravity gravity(forces, matter, -SimTK::ZAxis, 9.81);
  const SimTK::Body::Rigid body(
      SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::UnitInertia(0.01)));
  SimTK::MobilizedBody parent = matter.Ground();
  for (int i = 0; i < 5; ++i) {
    parent = SimTK::MobilizedBody::Ball(parent, SimTK::Transform(SimTK::Vec3(0, 0, 0.03)), body,
                                        SimTK::Transform());
  }
  SimTK::State state = system.realizeTopology();
  system.realize(state, SimTK::Stage::Dynamics);
  // Five unit masses stacked at 3 cm spacing: PE = m g sum(z).
  EXPECT_EQ(state.getNU(), 15);
  EXPECT_NEAR(system.calcPotentialEnergy(state), 9.81 * 0.03 * (1 + 2 + 3 + 4 + 5), 1e-12);
}
