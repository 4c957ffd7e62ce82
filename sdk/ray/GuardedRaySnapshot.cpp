// SPDX-License-Identifier: MIT
#include "sdk/ray/GuardedRaySnapshot.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sdk/math/Types.h"

namespace cinetrack {

namespace {

bool withinRayBound(float v) {
  return std::abs(static_cast<double>(v)) <= kMaxRayCoordinate;  // false for NaN
}

[[noreturn]] void reportBug(const RayQuery* rays, size_t count, size_t bad, float epsilon) {
  const RayQuery& r = rays[bad];
  std::fprintf(stderr,
               "cinetrack ray check: ray %zu of %zu cannot be traced: origin (%g, %g, %g), "
               "target (%g, %g, %g), epsilon %g (a bug in cinetrack: please report it)\n",
               bad, count, r.origin[0], r.origin[1], r.origin[2], r.target[0], r.target[1],
               r.target[2], epsilon);
  std::abort();
}

}  // namespace

bool rayIsFinite(const RayQuery& ray) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(ray.origin[i]) || !std::isfinite(ray.target[i])) return false;
  return true;
}

bool rayIsTraceable(const RayQuery& ray) {
  for (int i = 0; i < 3; ++i)
    if (!withinRayBound(ray.origin[i]) || !withinRayBound(ray.target[i])) return false;
  return true;
}

bool epsilonIsTraceable(float epsilon) { return std::isfinite(epsilon) && epsilon >= 0.0f; }

Status GuardedRaySnapshot::run(Call call, const RayQuery* rays, size_t count, float epsilon,
                               RayClass* classes) const {
  size_t untraceable = 0;
  for (size_t i = 0; i < count; ++i) {
    if (rayIsTraceable(rays[i])) continue;
    if (abortOnBug_ && !rayIsFinite(rays[i])) reportBug(rays, count, i, epsilon);
    ++untraceable;
  }
  if (!epsilonIsTraceable(epsilon)) {
    if (abortOnBug_ && count > 0) reportBug(rays, count, 0, epsilon);
    untraceable = count;
  }
  const auto trace = [&](const RayQuery* batch, size_t n, RayClass* out) {
    switch (call) {
      case Call::Pooled:
        traced_->classify(batch, n, epsilon, out);
        return Status::ok();
      case Call::CallingThread:
        traced_->classifyOnCallingThread(batch, n, epsilon, out);
        return Status::ok();
      case Call::Checked:
        break;
    }
    return traced_->classifyChecked(batch, n, epsilon, out);
  };
  if (untraceable == 0) return trace(rays, count, classes);

  // The rare batch with rays out of the world: the others are traced together, in order.
  std::vector<RayQuery> traceable;
  std::vector<size_t> positions;
  if (epsilonIsTraceable(epsilon)) {
    traceable.reserve(count - untraceable);
    positions.reserve(count - untraceable);
    for (size_t i = 0; i < count; ++i)
      if (rayIsTraceable(rays[i])) {
        traceable.push_back(rays[i]);
        positions.push_back(i);
      }
  }
  std::vector<RayClass> tracedClasses(traceable.size());
  Status status = traceable.empty() ? Status::ok()
                                    : trace(traceable.data(), traceable.size(), tracedClasses.data());
  for (size_t i = 0; i < count; ++i) classes[i] = RayClass::Collided;
  for (size_t j = 0; j < positions.size(); ++j) classes[positions[j]] = tracedClasses[j];
  return status;
}

void GuardedRaySnapshot::classify(const RayQuery* rays, size_t count, float epsilon,
                                  RayClass* classes) const {
  static_cast<void>(run(Call::Pooled, rays, count, epsilon, classes));
}

void GuardedRaySnapshot::classifyOnCallingThread(const RayQuery* rays, size_t count,
                                                 float epsilon, RayClass* classes) const {
  static_cast<void>(run(Call::CallingThread, rays, count, epsilon, classes));
}

Status GuardedRaySnapshot::classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                                           RayClass* classes) const {
  return run(Call::Checked, rays, count, epsilon, classes);
}

bool rayChecksAbort() {
#if defined(CINETRACK_RAY_CHECKS)
  return true;
#else
  return false;
#endif
}

RaySnapshotPtr guarded(RaySnapshotPtr snapshot) {
  if (!snapshot) return snapshot;
  return std::make_shared<GuardedRaySnapshot>(std::move(snapshot), rayChecksAbort());
}

}  // namespace cinetrack
