// Determinism (Box2D v3's test_determinism): the same assembly and settings give bit-identical
// states, run after run and build after build. The committed hash is the state of a 12-voussoir
// arch after the screening release; it changes only when the simulation itself changes (Bullet
// version, world settings, protocol, assembly geometry) — then re-measure it, say why in the
// commit, and check the physics tests still hold. Last change: the hull-pair separating-axis
// cache (sim/sat_cache.h) and the settle that ends once the displacements rest, then the screening
// preset at 480 Hz x 30 (issue 18: inside both arch goals).
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>

#include "sim/assemblies.h"
#include "sim/protocols.h"

namespace masonry::sim {
namespace {

StabilityReport small_arch_release() {
  ArchParams p;
  p.blocks = 12;
  p.thickness = 0.2;
  SimSettings s = preset("screening");
  s.settle_s = 2.0;
  return run_formwork_removal(make_arch(p), s);
}

TEST(Determinism, SmallArchReleaseHasTheCommittedStateHash) {
  const StabilityReport a = small_arch_release();
  const StabilityReport b = small_arch_release();
  EXPECT_EQ(a.state_hash, b.state_hash) << "two runs in one process differ";
  EXPECT_TRUE(a.stable);
  std::printf("state hash %016" PRIx64 "\n", a.state_hash);
  EXPECT_EQ(a.state_hash, UINT64_C(0xd2d4ad30b093dc19)) << "re-measure only when the simulation changed on purpose";
}

}  // namespace
}  // namespace masonry::sim
