/* SPDX-License-Identifier: MIT */
#pragma once
// The ray guard: the layer between every caller and a backend's snapshot. Scene wraps each
// snapshot it publishes in one, so that no ray a backend cannot trace ever reaches it.
//
// - A ray with an end beyond kMaxRayCoordinate is not traced and reads Collided: every
//   input is bounded by kMaxCoordinateMagnitude, but what the camera adds to the target
//   (offsets, viewpoints, the tracks' reach) can carry a camera point past that bound,
//   and a point out of the world is no place for a camera. The backend traces the rest.
// - A non-finite ray end or epsilon is a bug in cinetrack, never data. With the CMake
//   option CINETRACK_RAY_CHECKS (on in debug, sanitizer and fuzz builds) the guard reports
//   it and aborts, as an assertion would; otherwise the ray reads Collided like one out of
//   bounds, so a release build never hands it to a backend either.

#include <memory>

#include "sdk/ray/RayBackend.h"

namespace cinetrack {

// Whether both ends of the ray are finite and within kMaxRayCoordinate.
bool rayIsTraceable(const RayQuery& ray);
bool rayIsFinite(const RayQuery& ray);
bool epsilonIsTraceable(float epsilon);

class GuardedRaySnapshot final : public RaySnapshot {
 public:
  // abortOnBug: report a non-finite ray or epsilon and abort (CINETRACK_RAY_CHECKS).
  GuardedRaySnapshot(RaySnapshotPtr traced, bool abortOnBug)
      : traced_(std::move(traced)), abortOnBug_(abortOnBug) {}

  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override;
  void classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                               RayClass* classes) const override;
  Status classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                         RayClass* classes) const override;
  const RaySnapshot& traced() const override { return traced_->traced(); }

 private:
  enum class Call { Pooled, CallingThread, Checked };
  Status run(Call call, const RayQuery* rays, size_t count, float epsilon,
             RayClass* classes) const;

  RaySnapshotPtr traced_;
  bool abortOnBug_;
};

// snapshot wrapped in the guard, aborting on bugs where the build enables ray checks.
RaySnapshotPtr guarded(RaySnapshotPtr snapshot);
// Whether this build's guards abort on a non-finite ray (CINETRACK_RAY_CHECKS).
bool rayChecksAbort();

}  // namespace cinetrack
