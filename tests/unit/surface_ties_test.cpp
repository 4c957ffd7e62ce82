// SPDX-License-Identifier: MIT
// The tie rule where surfaces meet (docs/ARCHITECTURE.md, "When surfaces meet";
// sdk/ray/SurfaceTies.h), hand-built the way levels are: walls touching walls, stacked
// boxes, duplicated faces, floor modules meeting under a wall. Each case casts a fan of
// rays whose first front hit meets a back face at the same distance (the tie), and rays
// beside it where no tie exists, and expects the rule's class on every backend: Embree
// (packets and single rays), the brute-force reference and Vulkan (skipped, with the
// reason, without a ray-tracing device). Without the rule the tied rays' classes are
// whatever each backend's traversal order gives, and these cases fail.

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/ray/SurfaceTies.h"
#include "sdk/scene/Scene.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/LockstepScenes.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "tests/support/VulkanTestContext.h"
#endif

namespace cinetrack::test {
namespace {

struct TieBackend {
  std::string name;
  // Null, with the reason in *whyNot, when the backend cannot run here.
  std::function<std::unique_ptr<RayBackend>(std::string* whyNot)> make;
};
void PrintTo(const TieBackend& backend, std::ostream* os) {
  *os << backend.name;
}

std::unique_ptr<RayBackend> makeEmbree(EmbreeTraceMode mode, std::string* whyNot) {
  auto backend = EmbreeRayBackend::create(0);
  if (!backend) {
    *whyNot = backend.status().message();
    return nullptr;
  }
  backend.value()->setTraceMode(mode);
  return std::move(backend).value();
}

std::vector<TieBackend> tieBackends() {
  std::vector<TieBackend> out{
      {"EmbreePackets", [](std::string* w) { return makeEmbree(EmbreeTraceMode::Packets16, w); }},
      {"EmbreeSingleRays",
       [](std::string* w) { return makeEmbree(EmbreeTraceMode::SingleRays, w); }},
      {"BruteForce",
       [](std::string*) -> std::unique_ptr<RayBackend> {
         return std::make_unique<BruteForceRayBackend>();
       }},
  };
#if CINETRACK_HAS_VULKAN
  out.push_back({"Vulkan", [](std::string* whyNot) -> std::unique_ptr<RayBackend> {
                   std::string reason;
                   auto context = testVulkanContext(&reason);
                   if (!context) {
                     *whyNot = "no Vulkan ray-tracing device: " + reason;
                     return nullptr;
                   }
                   auto backend = VulkanRayBackend::create(std::move(context));
                   if (!backend) {
                     *whyNot = backend.status().message();
                     return nullptr;
                   }
                   return std::move(backend).value();
                 }});
#endif
  return out;
}

// One expected class for a fan of rays.
struct RayFan {
  const char* what;
  std::vector<RayQuery> rays;
  RayClass expected;
};

// Rays from every origin to every target.
std::vector<RayQuery> fan(const std::vector<Vec3>& origins, const std::vector<Vec3>& targets) {
  std::vector<RayQuery> out;
  for (const Vec3& o : origins)
    for (const Vec3& t : targets) out.push_back(ray(o, t));
  return out;
}

// Points on a small grid around centre: n x n x n, spacing step on each axis where the
// axis' step is non-zero.
std::vector<Vec3> grid(const Vec3& centre, const Vec3& step, int n = 3) {
  std::vector<Vec3> out;
  const double h = 0.5 * (n - 1);
  for (int i = 0; i < (step.x() != 0 ? n : 1); ++i)
    for (int j = 0; j < (step.y() != 0 ? n : 1); ++j)
      for (int k = 0; k < (step.z() != 0 ? n : 1); ++k)
        out.push_back(centre + Vec3((step.x() != 0 ? i - h : 0) * step.x(),
                                    (step.y() != 0 ? j - h : 0) * step.y(),
                                    (step.z() != 0 ? k - h : 0) * step.z()));
  return out;
}

class SurfaceTies : public ::testing::TestWithParam<TieBackend> {
 protected:
  void SetUp() override {
    std::string whyNot;
    if (!reset(&whyNot) && GetParam().name == "Vulkan") GTEST_SKIP() << whyNot;
    ASSERT_NE(scene_, nullptr) << "backend could not be created: " << whyNot;
  }

  // A new, empty scene on a new backend of the test's kind; false when it cannot be made.
  bool reset(std::string* whyNot) {
    scene_.reset();
    auto backend = GetParam().make(whyNot);
    if (!backend) return false;
    scene_ = std::make_unique<Scene>(std::move(backend));
    cube_ = addMesh(*scene_, makeBox(Vec3(0.5, 0.5, 0.5)));
    return true;
  }

  // The axis-aligned box [lo, hi] as an instance of the unit cube, as the scene files'
  // boxes are.
  void box(const Vec3& lo, const Vec3& hi, uint32_t flags = 0) {
    const Vec3 size = hi - lo;
    addInstance(*scene_, cube_, linearAt(size.asDiagonal(), 0.5 * (lo + hi)), flags);
  }

  // Every fan, classified twice in one batch (the answer must not change), against its
  // expected class.
  void expectFans(const std::vector<RayFan>& fans) {
    commit(*scene_);
    const RaySnapshotPtr rays = scene_->snapshot()->rays;
    for (const RayFan& f : fans) {
      ASSERT_FALSE(f.rays.empty()) << f.what;
      std::vector<RayQuery> batch = f.rays;
      batch.insert(batch.end(), f.rays.begin(), f.rays.end());
      std::vector<RayClass> classes(batch.size(), RayClass::Visible);
      rays->classify(batch.data(), batch.size(), kPlainCaseEpsilon, classes.data());
      size_t wrong = 0;
      for (size_t i = 0; i < batch.size(); ++i) {
        if (classes[i] == f.expected) continue;
        if (wrong++ < 3) {
          const RayQuery& r = batch[i];
          ADD_FAILURE() << f.what << ": ray from (" << r.origin[0] << ", " << r.origin[1] << ", "
                        << r.origin[2] << ") to (" << r.target[0] << ", " << r.target[1] << ", "
                        << r.target[2] << ") is " << rayClassName(classes[i]) << ", expected "
                        << rayClassName(f.expected);
        }
      }
      EXPECT_EQ(wrong, 0u) << f.what << ": " << wrong << " of " << batch.size() << " rays";
    }
  }

  std::unique_ptr<Scene> scene_;
  MeshId cube_ = kInvalidId;
};

// Two wall modules side by side, face on face at x = 13.37 (a level's coordinates, so
// the faces meet only within float rounding), one static and one moving: a camera inside
// the first wall looking through the second is inside geometry.
TEST_P(SurfaceTies, RayFromInsideAWallIntoATouchingWallIsCollided) {
  for (uint32_t flags : {0u, uint32_t(kInstanceDynamic)}) {
    SCOPED_TRACE(flags ? "second wall dynamic" : "both walls static");
    std::string whyNot;
    ASSERT_TRUE(reset(&whyNot)) << whyNot;
    box(Vec3(11.87, 0, -15.7), Vec3(13.37, 3, -15.4));
    box(Vec3(13.37, 0, -15.7), Vec3(14.87, 3, -15.4), flags);
    expectFans({
        {"inside the first wall, into the second",
         fan(grid(Vec3(12.6, 1.5, -15.55), Vec3(0.5, 0.6, 0.08)),
             grid(Vec3(14.1, 1.4, -15.56), Vec3(0.4, 0.5, 0.07))),
         RayClass::Collided},
        {"inside the first wall, through the second",
         fan(grid(Vec3(12.9, 1.2, -15.55), Vec3(0.3, 0.5, 0.06)),
             grid(Vec3(17.0, 1.6, -15.52), Vec3(0, 0.4, 0.05))),
         RayClass::Collided},
        {"in front of both walls, through both",
         fan(grid(Vec3(10.0, 1.5, -15.55), Vec3(0, 0.6, 0.08)),
             grid(Vec3(17.0, 1.6, -15.52), Vec3(0, 0.4, 0.05))),
         RayClass::Occluded},
        // With the second wall moving the first is tie-free among the static triangles;
        // the way out of the moving wall lies in the window behind its face.
        {"inside the second wall, into the first",
         fan(grid(Vec3(14.1, 1.4, -15.56), Vec3(0.4, 0.5, 0.07)),
             grid(Vec3(12.6, 1.5, -15.55), Vec3(0.5, 0.6, 0.08))),
         RayClass::Collided},
    });
  }
}

// Two boxes stacked face on face, and a staircase of boxes standing on each other's
// sides: through every shared face from inside the box below or beside it.
TEST_P(SurfaceTies, RayThroughTheSharedFaceOfStackedBoxesIsCollided) {
  box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  box(Vec3(0, 1, 0), Vec3(1, 2, 1), kInstanceDynamic);
  std::vector<RayFan> fans{
      {"up from inside the lower box",
       fan(grid(Vec3(0.45, 0.5, 0.55), Vec3(0.2, 0.3, 0.2)),
           grid(Vec3(0.5, 3.0, 0.5), Vec3(0.3, 0, 0.3))),
       RayClass::Collided},
      {"down from inside the upper box",
       fan(grid(Vec3(0.55, 1.5, 0.45), Vec3(0.2, 0.3, 0.2)),
           grid(Vec3(0.5, -1.0, 0.5), Vec3(0.3, 0, 0.3))),
       RayClass::Collided},
      {"down from above both",
       fan(grid(Vec3(0.5, 3.0, 0.5), Vec3(0.3, 0, 0.3)),
           grid(Vec3(0.45, 0.5, 0.55), Vec3(0.2, 0.3, 0.2))),
       RayClass::Occluded},
  };
  // Steps 0.3 m deep and 0.2 m high, each standing against the one before.
  for (int i = 0; i < 5; ++i) box(Vec3(3 + 0.3 * i, 0, 0), Vec3(3.3 + 0.3 * i, 0.2 * (i + 1), 1.2));
  for (int i = 0; i < 4; ++i) {
    const double x = 3.15 + 0.3 * i, y = 0.1 + 0.2 * i;
    fans.push_back({"inside a step, into the next one",
                    fan(grid(Vec3(x, y, 0.6), Vec3(0.1, 0.06, 0.3)),
                        grid(Vec3(x + 0.3, y + 0.02, 0.58), Vec3(0.1, 0.06, 0.3))),
                    RayClass::Collided});
  }
  expectFans(fans);
}

// A box and its exact duplicate (two modules placed twice), and two floor slabs that
// overlap with coplanar tops: coplanar faces of the same facing are one face.
TEST_P(SurfaceTies, RayAlongADuplicatedFaceHasThatFacesClass) {
  box(Vec3(-3, 0, 0), Vec3(-2, 1, 1));
  box(Vec3(-3, 0, 0), Vec3(-2, 1, 1), kInstanceDynamic);
  box(Vec3(0, -0.5, 0), Vec3(2, 0, 1));
  box(Vec3(1, -0.5, 0), Vec3(3, 0, 1));
  expectFans({
      {"into a duplicated box",
       fan(grid(Vec3(-2.5, 3.0, 0.5), Vec3(0.3, 0, 0.3)),
           grid(Vec3(-2.45, 0.5, 0.55), Vec3(0.2, 0.3, 0.2))),
       RayClass::Occluded},
      {"out of a duplicated box",
       fan(grid(Vec3(-2.45, 0.5, 0.55), Vec3(0.2, 0.3, 0.2)),
           grid(Vec3(-2.5, 3.0, 0.5), Vec3(0.3, 0, 0.3))),
       RayClass::Collided},
      // Shallow rays (about 2 degrees) meeting the coplanar tops where the slabs overlap.
      {"grazing down onto the overlapping tops",
       fan(grid(Vec3(-0.5, 0.05, 0.5), Vec3(0, 0.01, 0.2)),
           grid(Vec3(2.9, -0.05, 0.5), Vec3(0, 0.01, 0.2))),
       RayClass::Occluded},
      {"grazing up out of the overlap",
       fan(grid(Vec3(1.2, -0.01, 0.5), Vec3(0, 0.004, 0.2)),
           grid(Vec3(2.9, 0.05, 0.5), Vec3(0, 0.01, 0.2))),
       RayClass::Collided},
  });
}

// Two floor modules meeting at x = 1 under a wall that stands across the seam: the seam
// edge meets the wall's bottom face inside it (a T-junction). Rays graze the seam a
// millimetre to either side, from inside the wall, from inside a floor module and from
// the open air.
TEST_P(SurfaceTies, RayGrazingATJunctionSeamHasTheRulesClass) {
  box(Vec3(0, -0.5, 0), Vec3(1, 0, 2));
  box(Vec3(1, -0.5, 0), Vec3(2, 0, 2));
  box(Vec3(0.5, 0, 0.8), Vec3(1.5, 3, 1.1), kInstanceDynamic);
  std::vector<RayFan> fans;
  for (double side : {-1e-3, 1e-3}) {
    fans.push_back({"inside the wall, down onto the seam",
                    fan(grid(Vec3(1 + side, 0.8, 0.93), Vec3(0, 0.5, 0.03)),
                        grid(Vec3(1 + side, -0.3, 0.97), Vec3(0, 0.1, 0.04))),
                    RayClass::Collided});
    fans.push_back({"inside the wall, slanting down across the seam",
                    fan(grid(Vec3(1 - 3 * side, 0.3, 0.95), Vec3(0, 0.05, 0.03)),
                        grid(Vec3(1 + 30 * side, -0.2, 0.95), Vec3(0, 0.05, 0.03))),
                    RayClass::Collided});
    fans.push_back({"beside the wall, down onto the seam",
                    fan(grid(Vec3(1 + side, 1.0, 0.4), Vec3(0, 0.5, 0.1)),
                        grid(Vec3(1 + side, -0.3, 0.45), Vec3(0, 0.1, 0.1))),
                    RayClass::Occluded});
  }
  fans.push_back({"inside one floor module, across the seam into the other",
                  fan(grid(Vec3(0.7, -0.25, 0.4), Vec3(0.2, 0.1, 0.2)),
                      grid(Vec3(1.4, -0.24, 0.42), Vec3(0.2, 0.1, 0.2))),
                  RayClass::Collided});
  expectFans(fans);
}

// The window is short: a front face with the nearest back face farther than
// kSurfaceTieEpsilon behind it occludes, even where the object is thin.
TEST_P(SurfaceTies, ABackFaceBeyondTheWindowDoesNotCount) {
  const double thickness = 20.0 * kSurfaceTieEpsilon;
  box(Vec3(0, 0, 0), Vec3(1, 1, thickness));
  box(Vec3(2, 0, 0), Vec3(3, 1, thickness), kInstanceDynamic);
  expectFans({
      {"through a 2 mm sheet",
       fan(grid(Vec3(0.45, 0.55, -1), Vec3(0.2, 0.2, 0)),
           grid(Vec3(0.5, 0.5, 1), Vec3(0.2, 0.2, 0))),
       RayClass::Occluded},
      {"through a moving 2 mm sheet",
       fan(grid(Vec3(2.45, 0.55, -1), Vec3(0.2, 0.2, 0)),
           grid(Vec3(2.5, 0.5, 1), Vec3(0.2, 0.2, 0))),
       RayClass::Occluded},
  });
}

// A ray that clips a box's edge: in through a side 0.03 mm above the bottom edge, out
// through the bottom 0.042 mm further on, a tie between two faces of one box. Embree
// traces the box's faces as tie-free (nothing else is near them) and must look again at a
// hit that close to an edge; 0.3 mm above the edge the way out is beyond the window.
TEST_P(SurfaceTies, ARayClippingABoxEdgeIsCollided) {
  box(Vec3(0, 1, 0), Vec3(1, 2, 1));
  auto clipping = [](double above) {
    std::vector<RayQuery> rays;
    for (double z : {0.2, 0.35, 0.5, 0.65, 0.8})
      rays.push_back(ray(Vec3(-1, 2 + above, z), Vec3(0.5, 0.5 + above, z)));
    return rays;
  };
  expectFans({
      {"in 0.03 mm above the edge, out through the bottom", clipping(3e-5), RayClass::Collided},
      {"in 0.3 mm above the edge, out through the bottom", clipping(3e-4), RayClass::Occluded},
  });
}

// The same clipping rays at the bottom edge of boxes of many proportions, 10 m apart, so
// that the faces' heights over their edges differ up to 13-fold and a structure that
// reorders its triangles (Vulkan's, in Morton order) must keep each triangle's own heights.
TEST_P(SurfaceTies, RaysClippingTheEdgesOfBoxesOfManySizesAreCollided) {
  const double sizes[] = {0.3, 1.0, 4.0};
  std::vector<RayQuery> near, far;
  int placed = 0;
  for (double w : sizes)
    for (double h : sizes)
      for (double d : sizes) {
        const Vec3 lo(10.0 * (placed % 9), 1.0 + 10.0 * (placed / 9), 0.0);
        ++placed;
        box(lo, lo + Vec3(w, h, d));
        for (double f : {0.25, 0.5, 0.75})
          for (auto [above, out] : {std::pair{3e-5, &near}, std::pair{3e-4, &far}}) {
            const double z = lo.z() + f * d;
            // In through the side x = lo.x at `above` over the bottom edge, out through the
            // bottom `above` further on in x: 45 degrees down.
            out->push_back(ray(Vec3(lo.x() - 1.0, lo.y() + 1.0 + above, z),
                               Vec3(lo.x() + 0.5, lo.y() - 0.5 + above, z)));
          }
      }
  expectFans({
      {"in 0.03 mm above the edge, out through the bottom", near, RayClass::Collided},
      {"in 0.3 mm above the edge, out through the bottom", far, RayClass::Occluded},
  });
}

INSTANTIATE_TEST_SUITE_P(Backends, SurfaceTies, ::testing::ValuesIn(tieBackends()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cinetrack::test
