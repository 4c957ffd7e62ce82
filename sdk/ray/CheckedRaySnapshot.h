#pragma once
// The ray-check layer: a snapshot that validates every ray before the backend's own
// snapshot sees it. Scene wraps each snapshot it publishes in one when the build enables
// ray checks (CMake option CINETRACK_RAY_CHECKS, on in debug, sanitizer and fuzz builds),
// so that no ray with a non-finite or out-of-bound end, nor a bad epsilon, reaches a
// backend unnoticed: such a ray is a bug in cinetrack (every input that feeds a position
// is bounded), and the check reports it and aborts, as an assertion would.

#include <memory>

#include "sdk/ray/RayBackend.h"

namespace cinetrack {

// Whether ray ends and epsilon are what every backend may be handed: finite, every
// coordinate within kMaxCoordinateMagnitude, epsilon finite and >= 0.
bool rayIsTraceable(const RayQuery& ray);
bool epsilonIsTraceable(float epsilon);

class CheckedRaySnapshot final : public RaySnapshot {
 public:
  explicit CheckedRaySnapshot(RaySnapshotPtr traced) : traced_(std::move(traced)) {}

  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override;
  void classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                               RayClass* classes) const override;
  Status classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                         RayClass* classes) const override;
  const RaySnapshot& traced() const override { return traced_->traced(); }

 private:
  RaySnapshotPtr traced_;
};

// snapshot itself, or snapshot wrapped in the ray-check layer when the build enables it.
RaySnapshotPtr withRayChecks(RaySnapshotPtr snapshot);

}  // namespace cinetrack
