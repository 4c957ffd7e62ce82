#include "sdk/ray/CheckedRaySnapshot.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sdk/math/Types.h"

namespace cinetrack {

namespace {

bool coordinateIsTraceable(float v) {
  return std::isfinite(v) && std::abs(static_cast<double>(v)) <= kMaxCoordinateMagnitude;
}

[[noreturn]] void reportUntraceable(const RayQuery* rays, size_t count, size_t bad, float epsilon) {
  const RayQuery& r = rays[bad];
  std::fprintf(stderr,
               "cinetrack ray check: ray %zu of %zu cannot be traced: origin (%g, %g, %g), "
               "target (%g, %g, %g), epsilon %g (a bug in cinetrack: please report it)\n",
               bad, count, r.origin[0], r.origin[1], r.origin[2], r.target[0], r.target[1],
               r.target[2], epsilon);
  std::abort();
}

void check(const RayQuery* rays, size_t count, float epsilon) {
  for (size_t i = 0; i < count; ++i)
    if (!rayIsTraceable(rays[i]) || !epsilonIsTraceable(epsilon))
      reportUntraceable(rays, count, i, epsilon);
}

}  // namespace

bool rayIsTraceable(const RayQuery& ray) {
  for (int i = 0; i < 3; ++i)
    if (!coordinateIsTraceable(ray.origin[i]) || !coordinateIsTraceable(ray.target[i]))
      return false;
  return true;
}

bool epsilonIsTraceable(float epsilon) {
  return std::isfinite(epsilon) && epsilon >= 0.0f;
}

void CheckedRaySnapshot::classify(const RayQuery* rays, size_t count, float epsilon,
                                  RayClass* classes) const {
  check(rays, count, epsilon);
  traced_->classify(rays, count, epsilon, classes);
}

void CheckedRaySnapshot::classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                                                 RayClass* classes) const {
  check(rays, count, epsilon);
  traced_->classifyOnCallingThread(rays, count, epsilon, classes);
}

Status CheckedRaySnapshot::classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                                           RayClass* classes) const {
  check(rays, count, epsilon);
  return traced_->classifyChecked(rays, count, epsilon, classes);
}

RaySnapshotPtr withRayChecks(RaySnapshotPtr snapshot) {
#if defined(CINETRACK_RAY_CHECKS)
  if (snapshot) return std::make_shared<CheckedRaySnapshot>(std::move(snapshot));
#endif
  return snapshot;
}

}  // namespace cinetrack
