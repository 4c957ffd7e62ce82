// SPDX-License-Identifier: MIT
#include "samples/common/FallingBoxSpawner.h"

#include <cmath>

#include "samples/common/SampleRandom.h"

namespace ctsamples {
namespace {

// Separate tags keep a box's size stream apart from its throw streams.
constexpr uint64_t kSizeTag = 0x73697A65ull;   // "size"
constexpr uint64_t kThrowTag = 0x7468726Full;  // "thro"

uint64_t streamOf(uint64_t tag, int group, int box, uint64_t throwNumber) {
  return mixBits(mixBits(mixBits(tag ^ static_cast<uint64_t>(group)) ^ static_cast<uint64_t>(box)) ^
                 throwNumber);
}

Vec3 uniformIn(SampleRandom& random, const Vec3& low, const Vec3& high) {
  // Drawn in a fixed order (x, y, z) on separate statements: the order in which function
  // arguments are evaluated is unspecified and would change the numbers between compilers.
  const double x = random.uniform(low.x(), high.x());
  const double y = random.uniform(low.y(), high.y());
  const double z = random.uniform(low.z(), high.z());
  return Vec3(x, y, z);
}

}  // namespace

Vec3 fallingBoxSize(const DynamicSection& dynamic, int group, int box) {
  SampleRandom random(dynamic.seed, streamOf(kSizeTag, group, box, 0));
  const FallingBoxes& boxes = dynamic.boxes[static_cast<size_t>(group)];
  return uniformIn(random, boxes.sizeMin, boxes.sizeMax);
}

BoxThrow fallingBoxThrow(const DynamicSection& dynamic, int group, int box, uint64_t throwNumber) {
  SampleRandom random(dynamic.seed, streamOf(kThrowTag, group, box, throwNumber));
  const FallingBoxes& boxes = dynamic.boxes[static_cast<size_t>(group)];
  BoxThrow result;
  result.position = uniformIn(random, boxes.spawnMin, boxes.spawnMax);
  // A uniformly distributed rotation (Shoemake's method).
  constexpr double kTwoPi = 6.28318530717958647692;
  const double u1 = random.uniform(), u2 = random.uniform(), u3 = random.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  result.orientation = Eigen::Quaterniond(b * std::cos(kTwoPi * u3), a * std::sin(kTwoPi * u2),
                                          a * std::cos(kTwoPi * u2), b * std::sin(kTwoPi * u3));
  result.orientation.normalize();
  result.velocity = uniformIn(random, boxes.velocityMin, boxes.velocityMax);
  const Vec3 spin = Vec3::Constant(boxes.angularSpeedMax);
  result.angularVelocity = uniformIn(random, -spin, spin);
  result.lifetimeS = random.uniform(boxes.lifetimeMinS, boxes.lifetimeMaxS);
  return result;
}

}  // namespace ctsamples
