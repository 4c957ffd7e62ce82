// SPDX-License-Identifier: MIT
// The CPU track evaluator against fake ray snapshots defined here: an analytic infinite
// wall (rays crossing it from its front side are occluded, from its back side collided),
// a recorder of every ray cast, and a scripted snapshot whose class is a hash of the ray;
// and swept collision against thin slabs and a box in an Embree scene. Expected texture,
// histogram and cost values follow from the geometry by hand.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "sdk/costs/TimeWeight.h"
#include "sdk/costs/TrackCostAccumulator.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/scene/Scene.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/Shapes.h"

#if CINETRACK_HAS_EMBREE
#include "backends/embree_cpu/EmbreeRayBackend.h"
#endif

namespace cinetrack {
namespace {

Vec3 toVec3(const float* p) {
  return Vec3(p[0], p[1], p[2]);
}

// The plane normal . x = offset, normal pointing to its front side. A ray whose traced
// segment (tfar = length - epsilon) crosses it strictly hits it: from the front side a
// front face (Occluded), from behind a back face (Collided). The wall has a top: an
// inside probe, which rises to the world bound here (these snapshots never went through
// a Scene), passes over it.
class WallSnapshot final : public RaySnapshot {
 public:
  WallSnapshot(const Vec3& normal, double offset) : normal_(normal), offset_(offset) {}

  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    for (size_t i = 0; i < count; ++i) {
      if (rays[i].target[1] >= static_cast<float>(kMaxCoordinateMagnitude)) {
        classes[i] = RayClass::Visible;
        continue;
      }
      const Vec3 o = toVec3(rays[i].origin), t = toVec3(rays[i].target);
      const double length = (t - o).norm();
      const Vec3 end = o + (t - o) * ((length - epsilon) / length);
      const double a = normal_.dot(o) - offset_, b = normal_.dot(end) - offset_;
      classes[i] = (a > 0 && b < 0)   ? RayClass::Occluded
                   : (a < 0 && b > 0) ? RayClass::Collided
                                      : RayClass::Visible;
    }
  }

 private:
  Vec3 normal_;
  double offset_;
};

class EmptySnapshot final : public RaySnapshot {
 public:
  void classify(const RayQuery*, size_t count, float, RayClass* classes) const override {
    std::fill(classes, classes + count, RayClass::Visible);
  }
};

// A class for every ray that depends only on its bits: the same on every run and
// thread, and all three classes well mixed.
RayClass hashedClass(const RayQuery& ray, uint64_t salt = 0) {
  uint64_t h = 1469598103934665603ull ^ (salt * 0x9e3779b97f4a7c15ull);
  unsigned char bytes[sizeof(RayQuery)];
  std::memcpy(bytes, &ray, sizeof ray);
  for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  const uint64_t r = (h >> 29) % 10;
  return r < 5 ? RayClass::Visible : r < 8 ? RayClass::Occluded : RayClass::Collided;
}

// A scene that classifies each ray by a hash of its bytes; the salt makes another scene.
class HashSnapshot final : public RaySnapshot {
 public:
  explicit HashSnapshot(uint64_t salt = 0) : salt_(salt) {}
  void classify(const RayQuery* rays, size_t count, float, RayClass* classes) const override {
    for (size_t i = 0; i < count; ++i) classes[i] = hashedClass(rays[i], salt_);
  }

 private:
  uint64_t salt_;
};

// Step k of a track classified the simple way against the scene hashedClass(., salt)
// stands for: the N target rays from the camera point, the sweep from the point before,
// and the inside probe up from the camera point (to the world bound: these snapshots
// never went through a Scene).
struct ReferenceStep {
  int occluded = 0, collided = 0;
  bool crossed = false;
};
ReferenceStep referenceStep(const EvaluationRequest& request, const WorldTrack& track, int k,
                            uint64_t salt = 0) {
  const double steps = request.steps;
  const Vec3 camera = track.position(k / steps);
  ReferenceStep step;
  for (const Vec3& offset : request.sampleOffsets) {
    RayQuery ray{};
    const Vec3 target = request.sphereCentres[k] + offset;
    for (int c = 0; c < 3; ++c) {
      ray.origin[c] = static_cast<float>(camera[c]);
      ray.target[c] = static_cast<float>(target[c]);
    }
    const RayClass cls = hashedClass(ray, salt);
    step.occluded += cls == RayClass::Occluded;
    step.collided += cls == RayClass::Collided;
  }
  RayQuery sweep{};
  const Vec3 previous = track.position((k - 1) / steps);
  for (int c = 0; c < 3; ++c) {
    sweep.origin[c] = static_cast<float>(previous[c]);
    sweep.target[c] = static_cast<float>(camera[c]);
  }
  const RayQuery probe = insideProbe(camera, insideProbeTopY(kMaxCoordinateMagnitude));
  step.crossed = hashedClass(sweep, salt) != RayClass::Visible ||
                 hashedClass(probe, salt) == RayClass::Collided;
  return step;
}

// Keeps every batch (one per classify call) for inspection; everything is visible.
class RecordingSnapshot final : public RaySnapshot {
 public:
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    batches.emplace_back(rays, rays + count);
    epsilons.push_back(epsilon);
    std::fill(classes, classes + count, RayClass::Visible);
  }
  mutable std::vector<std::vector<RayQuery>> batches;
  mutable std::vector<float> epsilons;

 private:
  mutable std::mutex mutex_;
};

HalfAxisScales scales(double plusX, double minusX, double plusY, double minusY) {
  HalfAxisScales s;
  s.value = {plusX, minusX, plusY, minusY};
  return s;
}

// A request over `set` with the config's defaults but `steps` steps and the camera as a
// point (the camera-radius tests set their own), M from q_start to q_goal, and the
// sphere centre at each step given by `centre(k)`.
EvaluationRequest makeRequest(const TrackSet& set, int steps, const Vec3& qStart, const Vec3& qGoal,
                              const HalfAxisScales& s, const std::function<Vec3(int)>& centre) {
  PlannerConfig config;
  config.tracks.steps = steps;
  EvaluationRequest r = EvaluationRequest::fromConfig(config);
  r.cameraRadius = 0;
  r.tracks = &set;
  r.transform = AnimationTransform::build(qStart, qGoal, Vec3(0, 0, -1), 1.0, s);
  r.startTime = 2.0;
  for (int k = 0; k <= steps; ++k) r.sphereCentres.push_back(centre(k));
  r.halfAxisExtents = set.halfAxisExtents(steps);
  return r;
}

// A request with nothing symmetric about it (M off the axes, unequal scales, a target
// walking sideways), so a step, axis or sign mixed up anywhere shows in the costs.
EvaluationRequest makeOffAxisRequest(const TrackSet& set, int steps) {
  return makeRequest(set, steps, Vec3(2, 1, 0), Vec3(-1, 1.5, 4), scales(0.8, 0.5, 1.0, 0.25),
                     [](int k) { return Vec3(-2 + 0.05 * k, 1.2, 3); });
}

EvaluationResult evaluateOk(TrackEvaluator& evaluator, const RaySnapshot& scene,
                            const EvaluationRequest& request) {
  Result<EvaluationResult> r = evaluator.evaluate(scene, request);
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return r.isOk() ? std::move(r).value() : EvaluationResult{};
}

double weightDt(const EvaluationRequest& r, int k) {
  const TimeWeight w(r.startTime, r.costs.decaySigma, r.costs.decayFloor);
  return w(r.startTime + k * r.dt) * r.dt;
}

// Whether the camera's segment from step k - 1 to step k of canonical track `track`
// passes through the plane x = 0 (M the identity, so canonical is world).
bool crossesPlaneXZero(const CanonicalTrack& track, int steps, int k) {
  const double before = track.position(static_cast<double>(k - 1) / steps).x();
  const double after = track.position(static_cast<double>(k) / steps).x();
  return (before > 0 && after < 0) || (before < 0 && after > 0);
}

TEST(CpuTrackEvaluator, WallInFrontOccludesExactlyTheCameraPointsOnItsFarSide) {
  // M is the identity (q_start = 0, q_goal = (0,0,1), scales 1): world = canonical.
  // Wall x = 0 facing +x; the target sits at x = -10. A camera point with x > 0 looks
  // through the wall's front: all N rays occluded. With x < 0 nothing is in the way.
  const int steps = 10;
  const TrackSet set = TrackSet::sample(40, 5.0, 1);
  EvaluationRequest request =
      makeRequest(set, steps, Vec3::Zero(), Vec3(0, 0, 1), scales(1, 1, 1, 1),
                  [](int) { return Vec3(-10, 0, 0.5); });
  request.wantVisibilityTexture = true;
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, WallSnapshot(Vec3(1, 0, 0), 0.0), request);

  ASSERT_EQ(result.visibilityTexture.tracks, 40);
  ASSERT_EQ(result.visibilityTexture.steps, steps);
  uint64_t occludedPoints = 0, plusXPoints = 0, minusXPoints = 0, failOnY = 0, successOnY = 0;
  uint64_t crossedSteps = 0;
  for (size_t j = 0; j < set.size(); ++j) {
    double occlusionIntegral = 0, crossingIntegral = 0;
    for (int k = 1; k <= steps; ++k) {
      const Vec3 p = set[j].position(static_cast<double>(k) / steps);
      const bool behindWall = p.x() > 0;
      const bool crosses = crossesPlaneXZero(set[j], steps, k);
      const size_t texel = result.visibilityTexture.index(j, k);
      EXPECT_EQ(result.visibilityTexture.occluded[texel], behindWall ? n : 0) << j << " " << k;
      EXPECT_EQ(result.visibilityTexture.collided[texel], 0);
      EXPECT_EQ(result.visibilityTexture.crossed[texel], crosses ? 1 : 0) << j << " " << k;
      occludedPoints += behindWall;
      crossedSteps += crosses;
      plusXPoints += p.x() >= 1e-6;
      minusXPoints += p.x() <= -1e-6;
      if (std::abs(p.y()) >= 1e-6) (behindWall ? failOnY : successOnY) += n;
      if (behindWall) occlusionIntegral += weightDt(request, k);
      if (crosses) crossingIntegral += weightDt(request, k);
    }
    EXPECT_NEAR(result.costs[j].occlusion, request.costs.weights.occlusion * occlusionIntegral,
                1e-12)
        << j;
    // No target ray collides; a step whose segment goes through the wall counts in full.
    EXPECT_NEAR(result.costs[j].collision, request.costs.weights.collision * crossingIntegral,
                1e-12)
        << j;
  }
  ASSERT_GT(occludedPoints, 50u);
  ASSERT_LT(occludedPoints, 350u);
  ASSERT_GT(crossedSteps, 10u);
  // The sweep rays and the inside probes (parallel to the wall, Visible) are cast too.
  EXPECT_EQ(result.rayCount, 40u * steps * (n + 2));
  EXPECT_EQ(result.occludedRays, occludedPoints * n);
  EXPECT_EQ(result.collidedRays, 0u);
  EXPECT_EQ(result.crossedSteps, crossedSteps);

  // Histograms (target rays only, the crossings are not counted): every +x point fails
  // all N rays, every -x point succeeds with all N.
  const HalfAxisHistograms& h = result.histograms;
  ASSERT_EQ(h.resolution, 8);
  auto sum = [&](const std::vector<uint32_t>& v, HalfAxis axis) {
    uint64_t s = 0;
    for (int b = 0; b < h.resolution; ++b) s += v[axis * h.resolution + b];
    return s;
  };
  EXPECT_EQ(sum(h.fail, kPlusX), plusXPoints * n);
  EXPECT_EQ(sum(h.success, kPlusX), 0u);
  EXPECT_EQ(sum(h.fail, kMinusX), 0u);
  EXPECT_EQ(sum(h.success, kMinusX), minusXPoints * n);
  EXPECT_EQ(sum(h.fail, kPlusY) + sum(h.fail, kMinusY), failOnY);
  EXPECT_EQ(sum(h.success, kPlusY) + sum(h.success, kMinusY), successOnY);
  // Bin by bin, with the shared binning rule.
  std::vector<uint32_t> fail(4 * 8, 0), success(4 * 8, 0);
  for (size_t j = 0; j < set.size(); ++j)
    for (int k = 1; k <= steps; ++k) {
      const Vec3 p = set[j].position(static_cast<double>(k) / steps);
      std::vector<uint32_t>& target = p.x() > 0 ? fail : success;
      const int x = HalfAxisHistograms::xBinIndex(p, request.halfAxisExtents, 8);
      const int y = HalfAxisHistograms::yBinIndex(p, request.halfAxisExtents, 8);
      if (x >= 0) target[x] += n;
      if (y >= 0) target[y] += n;
    }
  EXPECT_EQ(h.fail, fail);
  EXPECT_EQ(h.success, success);
}

TEST(CpuTrackEvaluator, CameraInsideTheWallSideCollides) {
  // The same wall, target at x = +10: camera points at x < 0 are behind the wall's
  // face and their rays leave through its back: collided.
  const int steps = 10;
  const TrackSet set = TrackSet::sample(30, 5.0, 2);
  EvaluationRequest request = makeRequest(set, steps, Vec3::Zero(), Vec3(0, 0, 1),
                                          scales(1, 1, 1, 1), [](int) { return Vec3(10, 0, 0.5); });
  request.wantVisibilityTexture = true;
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, WallSnapshot(Vec3(1, 0, 0), 0.0), request);
  uint64_t inside = 0;
  for (size_t j = 0; j < set.size(); ++j) {
    double collisionIntegral = 0;
    for (int k = 1; k <= steps; ++k) {
      const bool isInside = set[j].position(static_cast<double>(k) / steps).x() < 0;
      const bool crosses = crossesPlaneXZero(set[j], steps, k);
      const size_t texel = result.visibilityTexture.index(j, k);
      EXPECT_EQ(result.visibilityTexture.collided[texel], isInside ? n : 0);
      EXPECT_EQ(result.visibilityTexture.occluded[texel], 0);
      EXPECT_EQ(result.visibilityTexture.crossed[texel], crosses ? 1 : 0);
      inside += isInside;
      // max(collided / N, crossed): inside or crossing, the step costs in full, once.
      if (isInside || crosses) collisionIntegral += weightDt(request, k);
    }
    EXPECT_NEAR(result.costs[j].collision, request.costs.weights.collision * collisionIntegral,
                1e-12);
    EXPECT_EQ(result.costs[j].occlusion, 0.0);
  }
  EXPECT_EQ(result.collidedRays, inside * n);
  EXPECT_EQ(result.occludedRays, 0u);
  EXPECT_GT(result.crossedSteps, 0u);

  // Without sweep rays, collision is the share of collided target rays alone.
  request.sweptCollision = false;
  const EvaluationResult targetsOnly =
      evaluateOk(evaluator, WallSnapshot(Vec3(1, 0, 0), 0.0), request);
  for (size_t j = 0; j < set.size(); ++j) {
    double collisionIntegral = 0;
    for (int k = 1; k <= steps; ++k)
      if (set[j].position(static_cast<double>(k) / steps).x() < 0)
        collisionIntegral += weightDt(request, k);
    EXPECT_NEAR(targetsOnly.costs[j].collision, request.costs.weights.collision * collisionIntegral,
                1e-12);
  }
  EXPECT_EQ(targetsOnly.crossedSteps, 0u);
  EXPECT_EQ(targetsOnly.collidedRays, inside * n);
  EXPECT_EQ(targetsOnly.rayCount, 30u * steps * (n + 1));  // and the probes
}

TEST(CpuTrackEvaluator, CameraPointsUseTheHalfAxisScales) {
  // q_start = (5, 1, 2), q_goal = (5, 1, -2): z runs along world -z (length 4), x =
  // up x z = (-1, 0, 0). With +x scaled by 0.5 a camera point's world x is
  // 5 - 4 * 0.5 * p.x for p.x > 0 and 5 - 4 * 2 * p.x for p.x < 0 (-x scaled by 2).
  // A wall at world x = 4.8 facing -x, the target at world x = 20: occluded exactly when
  // 5 - 2 p.x < 4.8, i.e. p.x > 0.1; negative p.x moves the camera away from the wall.
  const int steps = 12;
  const TrackSet set = TrackSet::sample(60, 5.0, 4);
  EvaluationRequest request =
      makeRequest(set, steps, Vec3(5, 1, 2), Vec3(5, 1, -2), scales(0.5, 2.0, 1, 1),
                  [](int) { return Vec3(20, 1, 0); });
  request.wantVisibilityTexture = true;
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;
  const EvaluationResult result =
      evaluateOk(evaluator, WallSnapshot(Vec3(-1, 0, 0), -4.8), request);
  uint64_t occluded = 0;
  for (size_t j = 0; j < set.size(); ++j)
    for (int k = 1; k <= steps; ++k) {
      const double x = set[j].position(static_cast<double>(k) / steps).x();
      const bool expected = x > 0.1;
      EXPECT_EQ(result.visibilityTexture.occluded[result.visibilityTexture.index(j, k)],
                expected ? n : 0)
          << "track " << j << " step " << k << " canonical x " << x;
      occluded += expected;
    }
  EXPECT_GT(occluded, 20u);
  EXPECT_EQ(result.occludedRays, occluded * n);
}

TEST(CpuTrackEvaluator, CastsOneBatchPerTrackFromTheWorldTrackToTheSphereSamples) {
  const int steps = 7;
  const TrackSet set = TrackSet::sample(25, 5.0, 1);
  for (bool swept : {true, false})
    for (Continuity continuity : {Continuity::Penalty, Continuity::C1, Continuity::Blend}) {
      SCOPED_TRACE(std::string(swept ? "swept" : "not swept") + ", continuity " +
                   std::to_string(static_cast<int>(continuity)));
      EvaluationRequest request =
          makeRequest(set, steps, Vec3(1, 0, 1), Vec3(4, 1, -2), scales(0.7, 0.4, 1.3, 0.9),
                      [](int k) { return Vec3(3 + 0.1 * k, 1.2, -1 - 0.2 * k); });
      request.continuity = continuity;
      request.firstPlan = false;
      request.playedVelocity = Vec3(0.5, 0.1, -1.5);
      request.playedAcceleration = Vec3(-1.0, 0.3, 2.0);
      request.continuityBlendS = 0.2;  // of a 0.35 s horizon: steps 1 to 4 of 7 in the fade
      request.rayEpsilon = 2.5e-4f;
      request.sweptCollision = swept;
      const int n = request.targetSamples();

      RecordingSnapshot recorder;
      CpuTrackEvaluator evaluator;
      const EvaluationResult result = evaluateOk(evaluator, recorder, request);
      ASSERT_EQ(recorder.batches.size(), set.size());
      for (float e : recorder.epsilons) EXPECT_EQ(e, 2.5e-4f);
      const size_t perStep = n + (swept ? 1 : 0) + 1;
      EXPECT_EQ(result.rayCount, set.size() * steps * perStep);

      // The rays each track must cast, in order: step-major, each step's samples; then
      // with swept collision one segment per step, from the previous camera point to
      // the step's own; then one inside probe per step, up from the camera point to the
      // world bound (the recorder never went through a Scene).
      std::map<std::vector<char>, size_t> trackOfFirstOrigin;
      std::vector<std::vector<RayQuery>> expected(set.size());
      auto asFloats = [](const Vec3& from, const Vec3& to) {
        RayQuery ray{};
        for (int c = 0; c < 3; ++c) {
          ray.origin[c] = static_cast<float>(from[c]);
          ray.target[c] = static_cast<float>(to[c]);
        }
        return ray;
      };
      for (size_t j = 0; j < set.size(); ++j) {
        const WorldTrack track = WorldTrack::fromRequest(request, j);
        for (int k = 1; k <= steps; ++k) {
          const Vec3 origin = track.position(static_cast<double>(k) / steps);
          for (int s = 0; s < n; ++s)
            expected[j].push_back(
                asFloats(origin, request.sphereCentres[k] + request.sampleOffsets[s]));
        }
        for (int k = 1; swept && k <= steps; ++k)
          expected[j].push_back(asFloats(track.position(static_cast<double>(k - 1) / steps),
                                         track.position(static_cast<double>(k) / steps)));
        for (int k = 1; k <= steps; ++k) {
          const Vec3 camera = track.position(static_cast<double>(k) / steps);
          expected[j].push_back(insideProbe(camera, 1e7f));
        }
        const char* first = reinterpret_cast<const char*>(expected[j][0].origin);
        trackOfFirstOrigin[std::vector<char>(first, first + 12)] = j;
      }
      ASSERT_EQ(trackOfFirstOrigin.size(), set.size());
      std::vector<int> seen(set.size(), 0);
      for (const std::vector<RayQuery>& batch : recorder.batches) {
        ASSERT_EQ(batch.size(), static_cast<size_t>(steps) * perStep);
        const char* first = reinterpret_cast<const char*>(batch[0].origin);
        const auto it = trackOfFirstOrigin.find(std::vector<char>(first, first + 12));
        ASSERT_NE(it, trackOfFirstOrigin.end());
        const size_t j = it->second;
        ++seen[j];
        EXPECT_EQ(std::memcmp(batch.data(), expected[j].data(), batch.size() * sizeof(RayQuery)), 0)
            << "track " << j;
      }
      for (int count : seen) EXPECT_EQ(count, 1);
    }
}

TEST(CpuTrackEvaluator, C1StartsEveryCandidateWithThePlayedVelocity) {
  const int steps = 20;
  const TrackSet set = TrackSet::sample(50, 5.0, 1);
  EvaluationRequest request =
      makeRequest(set, steps, Vec3(0, 2, 0), Vec3(3, 2, -3), scales(0.6, 1.0, 0.8, 0.3),
                  [](int k) { return Vec3(1, 1.2, -0.1 * k); });
  request.firstPlan = false;
  request.playedVelocity = Vec3(1.0, 0.2, -0.5);
  request.continuity = Continuity::C1;
  const double h = request.horizon();
  for (size_t j = 0; j < set.size(); ++j) {
    const WorldTrack c1 = WorldTrack::fromRequest(request, j);
    const WorldTrack sampled(set[j], request.transform, h);
    EXPECT_LT((c1.velocity(0.0) - request.playedVelocity).norm(), 1e-12) << j;
    const double du = 1e-7;
    const Vec3 numeric = (c1.position(du) - c1.position(0.0)) / (du * h);
    EXPECT_LT((numeric - request.playedVelocity).norm(), 1e-5) << j;
    // End points and the end tangent are the sampled track's.
    EXPECT_LT((c1.position(0.0) - Vec3(0, 2, 0)).norm(), 1e-12);
    EXPECT_LT((c1.position(1.0) - Vec3(3, 2, -3)).norm(), 1e-12);
    EXPECT_LT((c1.velocity(1.0) - sampled.velocity(1.0)).norm(), 1e-12);
  }

  // The transition cost is then 0 for every track, while the penalty mode charges it.
  CpuTrackEvaluator evaluator;
  const EvaluationResult c1 = evaluateOk(evaluator, EmptySnapshot(), request);
  request.continuity = Continuity::Penalty;
  const EvaluationResult penalty = evaluateOk(evaluator, EmptySnapshot(), request);
  double penaltyTransitions = 0;
  for (size_t j = 0; j < set.size(); ++j) {
    EXPECT_EQ(c1.costs[j].transition, 0.0);
    penaltyTransitions += penalty.costs[j].transition;
    const Vec3 start = WorldTrack(set[j], request.transform, h).velocity(0.0);
    EXPECT_NEAR(penalty.costs[j].transition, transitionCost(request.playedVelocity, start, 0.2),
                1e-15);
  }
  EXPECT_GT(penaltyTransitions, 1.0);

  // On the first plan there is nothing to continue: tracks keep their own tangents.
  request.continuity = Continuity::C1;
  request.firstPlan = true;
  const WorldTrack first = WorldTrack::fromRequest(request, 0);
  EXPECT_LT((first.velocity(0.0) - WorldTrack(set[0], request.transform, h).velocity(0.0)).norm(),
            1e-15);
}

TEST(CpuTrackEvaluator, StraightTrackPastAFixedTargetCostsItsGeometry) {
  // Tangent radius 1e-9: every track is the straight segment from (0,0,0) to (0,0,1),
  // z = h01(u). The target sphere's centre stays at (3, 0, 0): D_k = (3, 0, -z_k),
  // so |D_k| = sqrt(9 + z_k^2) and the view turns by atan(z_k / 3) - atan(z_{k-1} / 3).
  const int steps = 25;
  const TrackSet set = TrackSet::sample(3, 1e-9, 1);
  EvaluationRequest request = makeRequest(set, steps, Vec3::Zero(), Vec3(0, 0, 1),
                                          scales(1, 1, 1, 1), [](int) { return Vec3(3, 0, 0); });
  request.costs.weights = {1, 1, 1, 1, 1, 1};
  request.costs.distanceMin = 3.05;  // steps with z_k < sqrt(3.05^2 - 9) = 0.5500 are out
  request.costs.distanceRangeRamp = 0.02;  // by up to 0.05 m: from 0 at the bound to 1 at 3.03 m
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, EmptySnapshot(), request);
  double viewAngle = 0, distanceChange = 0, distanceRange = 0;
  for (int k = 1; k <= steps; ++k) {
    const double z0 = HermiteBasis::at(static_cast<double>(k - 1) / steps).h01;
    const double z1 = HermiteBasis::at(static_cast<double>(k) / steps).h01;
    const double w = weightDt(request, k);
    viewAngle += (std::atan(z1 / 3) - std::atan(z0 / 3)) / M_PI * w;
    const double change = std::sqrt(9 + z1 * z1) - std::sqrt(9 + z0 * z0);
    distanceChange += (1 - std::exp(-change * change / 4e-3)) * w;
    distanceRange += std::clamp((3.05 - std::sqrt(9 + z1 * z1)) / 0.02, 0.0, 1.0) * w;
  }
  for (const CostBreakdown& c : result.costs) {
    EXPECT_NEAR(c.viewAngle, viewAngle, 1e-8);
    EXPECT_NEAR(c.distanceChange, distanceChange, 1e-8);
    // The tracks' 1e-9 tangents move each point by up to 1e-9 m, which the 0.02 m ramp
    // makes 5e-8 of cost per step.
    EXPECT_NEAR(c.distanceRange, distanceRange, 1e-8);
    EXPECT_EQ(c.occlusion, 0.0);
    EXPECT_EQ(c.transition, 0.0);  // first plan
    EXPECT_NEAR(c.total, viewAngle + distanceChange + distanceRange, 1e-8);
  }
  EXPECT_GT(distanceRange, 0.1);
  EXPECT_GT(viewAngle, 0.005);  // atan(1/3)/pi = 0.102 of turn, at weight * dt <= 0.05
}

// A first plan of 60 tracks in the open with the given weights, its choice and the
// runner-up by the costs that do not depend on the played velocity.
struct FirstChoice {
  TrackSet set = TrackSet::sample(60, 5.0, 1);
  EvaluationRequest request;
  EvaluationResult first;
  size_t best = 0, second = 0;

  explicit FirstChoice(const CostWeights& weights) {
    request = makeRequest(set, 10, Vec3::Zero(), Vec3(0, 0, 4), scales(1, 1, 1, 1),
                          [](int k) { return Vec3(3, 1.2, 0.4 * k); });
    request.costs.weights = weights;
    CpuTrackEvaluator evaluator;
    first = evaluateOk(evaluator, EmptySnapshot(), request);
    best = first.bestTrack;
    second = best == 0 ? 1 : 0;
    for (size_t j = 0; j < set.size(); ++j)
      if (j != best && first.costs[j].total < first.costs[second].total) second = j;
  }
  Vec3 startVelocity(size_t track) const {
    return WorldTrack(set[track], request.transform, request.horizon()).velocity(0.0);
  }
};

TEST(CpuTrackEvaluator, TransitionCostCanChangeTheChoice) {
  FirstChoice choice(CostWeights{0, 0, 0, 0.04, 0, 1.0});
  EvaluationRequest& request = choice.request;
  const EvaluationResult& first = choice.first;
  const size_t best = choice.best, second = choice.second;
  ASSERT_GT(first.costs[second].total, first.costs[best].total);
  CpuTrackEvaluator evaluator;

  // Play the runner-up's start velocity: it pays no transition, the winner pays for
  // the turn between the two, which outweighs their difference.
  request.firstPlan = false;
  request.playedVelocity = choice.startVelocity(second);
  const EvaluationResult next = evaluateOk(evaluator, EmptySnapshot(), request);
  EXPECT_EQ(next.costs[second].transition, 0.0);
  ASSERT_GT(next.costs[best].transition, first.costs[second].total - first.costs[best].total);
  EXPECT_NE(next.bestTrack, best);
  EXPECT_EQ(next.bestTrack, second);
  EXPECT_DOUBLE_EQ(next.bestCost(), next.costs[second].total);

  // A played speed under 0.05 m/s has no direction: back to the first choice.
  request.playedVelocity = request.playedVelocity.normalized() * 0.049;
  EXPECT_EQ(evaluateOk(evaluator, EmptySnapshot(), request).bestTrack, best);
}

// The velocity change alone (no turn cost): played at the runner-up's own start
// velocity, the runner-up changes nothing and the first choice pays for the difference.
TEST(CpuTrackEvaluator, VelocityChangeCostCanChangeTheChoice) {
  FirstChoice choice(CostWeights{0, 0, 0, 0.04, 0, 0, 1.0});
  EvaluationRequest& request = choice.request;
  const EvaluationResult& first = choice.first;
  const size_t best = choice.best, second = choice.second;
  ASSERT_GT(first.costs[second].total, first.costs[best].total);
  CpuTrackEvaluator evaluator;

  request.firstPlan = false;
  request.playedVelocity = choice.startVelocity(second);
  const Vec3 bestStart = choice.startVelocity(best);
  const EvaluationResult next = evaluateOk(evaluator, EmptySnapshot(), request);
  EXPECT_NEAR(next.costs[second].transition, 0.0, 1e-12);
  EXPECT_NEAR(next.costs[best].transition,
              velocityChangeCost(request.playedVelocity, bestStart, 1.0), 1e-9);
  ASSERT_GT(next.costs[best].transition, first.costs[second].total - first.costs[best].total);
  EXPECT_EQ(next.bestTrack, second);
}

TEST(CpuTrackEvaluator, TiesGoToTheLowestIndex) {
  std::vector<CostBreakdown> costs(4);
  costs[0].total = 3;
  costs[1].total = 1;
  costs[2].total = 2;
  costs[3].total = 1;
  EXPECT_EQ(lowestCostTrack(costs), 1u);
  costs[0].total = 1;
  EXPECT_EQ(lowestCostTrack(costs), 0u);

  // Every weight 0: every track costs 0, the first one wins.
  const TrackSet set = TrackSet::sample(30, 5.0, 1);
  EvaluationRequest request = makeRequest(set, 5, Vec3::Zero(), Vec3(0, 0, 2), scales(1, 1, 1, 1),
                                          [](int) { return Vec3(3, 0, 0); });
  request.costs.weights = {0, 0, 0, 0, 0, 0};
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, HashSnapshot(), request);
  for (const CostBreakdown& c : result.costs) EXPECT_EQ(c.total, 0.0);
  EXPECT_EQ(result.bestTrack, 0u);
}

TEST(CpuTrackEvaluator, MatchesAStraightforwardReferenceAndIsDeterministic) {
  const int steps = 30;
  const TrackSet set = TrackSet::sample(200, 5.0, 9);
  EvaluationRequest request = makeOffAxisRequest(set, steps);
  request.firstPlan = false;
  request.playedVelocity = Vec3(-0.3, 0, 0.9);
  request.wantVisibilityTexture = true;
  const int n = request.targetSamples();
  const HashSnapshot scene;
  CpuTrackEvaluator evaluator;
  const EvaluationResult a = evaluateOk(evaluator, scene, request);

  // The same plan scored track by track, the simple way.
  HalfAxisHistograms histograms = HalfAxisHistograms::zeros(request.histogramResolution);
  uint64_t crossedSteps = 0;
  for (size_t j = 0; j < set.size(); ++j) {
    const WorldTrack track = WorldTrack::fromRequest(request, j);
    TrackCostAccumulator acc(request.costs, n);
    acc.start(request.sphereCentres[0] - track.position(0.0));
    for (int k = 1; k <= steps; ++k) {
      const Vec3 camera = track.position(static_cast<double>(k) / steps);
      const auto [occluded, collided, crossed] = referenceStep(request, track, k);
      crossedSteps += crossed;
      ASSERT_EQ(a.visibilityTexture.occluded[a.visibilityTexture.index(j, k)], occluded);
      ASSERT_EQ(a.visibilityTexture.collided[a.visibilityTexture.index(j, k)], collided);
      ASSERT_EQ(a.visibilityTexture.crossed[a.visibilityTexture.index(j, k)], crossed ? 1 : 0);
      const Vec3 canonical = set[j].position(static_cast<double>(k) / steps);
      for (int bin : {HalfAxisHistograms::xBinIndex(canonical, request.halfAxisExtents, 8),
                      HalfAxisHistograms::yBinIndex(canonical, request.halfAxisExtents, 8)})
        if (bin >= 0) {
          histograms.fail[bin] += occluded + collided;
          histograms.success[bin] += n - occluded - collided;
        }
      acc.addStep(request.sphereCentres[k] - camera, occluded, collided, crossed,
                  weightDt(request, k));
    }
    const double transition =
        transitionCost(request.playedVelocity,
                       WorldTrack(set[j], request.transform, request.horizon()).velocity(0.0),
                       request.costs.weights.transition);
    const CostBreakdown expected = acc.finish(transition);
    EXPECT_NEAR(a.costs[j].total, expected.total, 1e-12) << j;
    EXPECT_NEAR(a.costs[j].occlusion, expected.occlusion, 1e-12);
    EXPECT_NEAR(a.costs[j].collision, expected.collision, 1e-12);
    EXPECT_NEAR(a.costs[j].viewAngle, expected.viewAngle, 1e-12);
    EXPECT_NEAR(a.costs[j].distanceChange, expected.distanceChange, 1e-12);
    EXPECT_NEAR(a.costs[j].distanceRange, expected.distanceRange, 1e-12);
    EXPECT_NEAR(a.costs[j].transition, expected.transition, 1e-15);
  }
  EXPECT_EQ(a.histograms.fail, histograms.fail);
  EXPECT_EQ(a.histograms.success, histograms.success);
  EXPECT_GT(a.occludedRays, a.rayCount / 5);
  EXPECT_GT(a.collidedRays, a.rayCount / 10);
  EXPECT_EQ(a.crossedSteps, crossedSteps);
  EXPECT_GT(crossedSteps, set.size() * steps / 5);

  // Bit-identical again, and on one thread.
  auto expectIdentical = [&](const EvaluationResult& b) {
    ASSERT_EQ(b.costs.size(), a.costs.size());
    EXPECT_EQ(std::memcmp(b.costs.data(), a.costs.data(), a.costs.size() * sizeof(CostBreakdown)),
              0);
    EXPECT_EQ(b.bestTrack, a.bestTrack);
    EXPECT_EQ(b.histograms.fail, a.histograms.fail);
    EXPECT_EQ(b.histograms.success, a.histograms.success);
    EXPECT_EQ(b.visibilityTexture.occluded, a.visibilityTexture.occluded);
    EXPECT_EQ(b.visibilityTexture.collided, a.visibilityTexture.collided);
    EXPECT_EQ(b.visibilityTexture.crossed, a.visibilityTexture.crossed);
    EXPECT_EQ(b.occludedRays, a.occludedRays);
    EXPECT_EQ(b.collidedRays, a.collidedRays);
  };
  expectIdentical(evaluateOk(evaluator, scene, request));
  CpuTrackEvaluator fresh(std::make_shared<TbbWorkerPool>(1));
  expectIdentical(evaluateOk(fresh, scene, request));
  // The texture is optional; nothing else changes without it.
  request.wantVisibilityTexture = false;
  const EvaluationResult plain = evaluateOk(evaluator, scene, request);
  EXPECT_TRUE(plain.visibilityTexture.occluded.empty());
  EXPECT_EQ(plain.visibilityTexture.tracks, 0);
  EXPECT_EQ(std::memcmp(plain.costs.data(), a.costs.data(), a.costs.size() * sizeof(CostBreakdown)),
            0);
}

TEST(CpuTrackEvaluator, ConcurrentPlansOnOneEvaluatorKeepTheirOwnRays) {
  // Two host threads plan at once with different targets: each worker's ray buffer must
  // hold the targets of the plan it is scoring, never the other's.
  const int steps = 20;
  const TrackSet set = TrackSet::sample(120, 5.0, 1);
  const EvaluationRequest a =
      makeRequest(set, steps, Vec3::Zero(), Vec3(0, 0, 3), scales(1, 1, 1, 1),
                  [](int k) { return Vec3(2, 1, 0.1 * k); });
  const EvaluationRequest b =
      makeRequest(set, steps, Vec3(1, 0, 0), Vec3(-2, 1, 2), scales(0.5, 1, 1, 0.5),
                  [](int k) { return Vec3(-1, 2, -0.1 * k); });
  const HashSnapshot scene;
  CpuTrackEvaluator evaluator;
  const EvaluationResult expectedA = evaluateOk(evaluator, scene, a);
  const EvaluationResult expectedB = evaluateOk(evaluator, scene, b);
  std::atomic<int> mismatches{0};
  auto run = [&](const EvaluationRequest& request, const EvaluationResult& expected) {
    for (int i = 0; i < 8; ++i) {
      Result<EvaluationResult> r = evaluator.evaluate(scene, request);
      if (!r.isOk() ||
          std::memcmp(r.value().costs.data(), expected.costs.data(),
                      expected.costs.size() * sizeof(CostBreakdown)) != 0 ||
          r.value().histograms.fail != expected.histograms.fail)
        ++mismatches;
    }
  };
  std::thread first(run, std::cref(a), std::cref(expectedA));
  std::thread second(run, std::cref(b), std::cref(expectedB));
  first.join();
  second.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(evaluator.preparationCount(), 1u);
}

TEST(CpuTrackEvaluator, PreparesEachTrackSetOnce) {
  const TrackSet set = TrackSet::sample(20, 5.0, 1);
  auto request = [](const TrackSet& s, int steps) {
    return makeRequest(s, steps, Vec3::Zero(), Vec3(0, 0, 3), scales(1, 1, 1, 1),
                       [](int) { return Vec3(2, 1, 1); });
  };
  CpuTrackEvaluator evaluator;
  const EmptySnapshot scene;
  evaluateOk(evaluator, scene, request(set, 10));
  EvaluationRequest moved = request(set, 10);
  moved.transform = AnimationTransform::build(Vec3(1, 1, 1), Vec3(4, 0, 2), Vec3(1, 0, 0), 1.0,
                                              scales(0.5, 0.5, 0.5, 0.5));
  evaluateOk(evaluator, scene, moved);  // a new transform reuses the preparation
  const TrackSet copy = set;            // the same content is the same set
  evaluateOk(evaluator, scene, request(copy, 10));
  EXPECT_EQ(evaluator.preparationCount(), 1u);
  evaluateOk(evaluator, scene, request(set, 12));
  EXPECT_EQ(evaluator.preparationCount(), 2u);
  const TrackSet other = TrackSet::sample(20, 5.0, 2);
  evaluateOk(evaluator, scene, request(other, 12));
  EXPECT_EQ(evaluator.preparationCount(), 3u);
}

TEST(CpuTrackEvaluator, RefusesRequestsNoBackendCanEvaluate) {
  const TrackSet set = TrackSet::sample(5, 5.0, 1);
  const EvaluationRequest good = makeRequest(set, 4, Vec3::Zero(), Vec3(0, 0, 1),
                                             scales(1, 1, 1, 1), [](int) { return Vec3(3, 0, 0); });
  CpuTrackEvaluator evaluator;
  const EmptySnapshot scene;
  ASSERT_TRUE(evaluator.evaluate(scene, good).isOk());
  auto expectRefused = [&](const EvaluationRequest& r, const char* field) {
    const Result<EvaluationResult> result = evaluator.evaluate(scene, r);
    ASSERT_FALSE(result.isOk()) << field;
    EXPECT_EQ(result.status().code(), StatusCode::InvalidArgument);
    EXPECT_NE(result.status().message().find(field), std::string::npos)
        << result.status().message();
  };
  EvaluationRequest r = good;
  r.tracks = nullptr;
  expectRefused(r, "tracks");
  const TrackSet empty;
  r = good;
  r.tracks = &empty;
  expectRefused(r, "tracks");
  r = good;
  r.sphereCentres.pop_back();
  expectRefused(r, "sphereCentres");
  r = good;
  r.sphereCentres[2].x() = std::nan("");
  expectRefused(r, "sphereCentres");
  r = good;
  r.sampleOffsets.assign(256, Vec3(0, 0.4, 0));
  expectRefused(r, "sampleOffsets");
  r = good;
  r.sampleOffsets.clear();
  expectRefused(r, "sampleOffsets");
  r = good;
  r.histogramResolution = 0;
  expectRefused(r, "histogramResolution");
  r = good;
  r.histogramResolution = 65;
  expectRefused(r, "histogramResolution");
  r = good;
  r.dt = 0;
  expectRefused(r, "dt");
  r = good;
  r.firstPlan = false;
  r.playedVelocity = Vec3(INFINITY, 0, 0);
  expectRefused(r, "playedVelocity");
  r = good;
  r.costs.decaySigma = 0;
  expectRefused(r, "decaySigma");
  r = good;
  r.costs.weights.occlusion = -1;
  expectRefused(r, "weights");
  r = good;
  r.halfAxisExtents.minusY = -1;
  expectRefused(r, "halfAxisExtents");
}

// ---- Swept collision -------------------------------------------------------------------
//
// Straight tracks (tangent radius 1e-9) from (0, 0, 0) to (0, 0, 4): camera point k is at
// z_k = 4 h01(k / 10) = 0.112, 0.416, 0.864, 1.408, 2.0, 2.592, 3.136, 3.584, 3.888, 4.0.
// The target sphere's centre keeps level with the camera, 3 m to its side, so the target
// rays run nearly horizontal (their z changes by at most 0.4 / 3 per metre of x) and miss
// the thin shapes below whenever the camera point is outside them.

#if CINETRACK_HAS_EMBREE
constexpr int kSweptSteps = 10;

// A committed Embree scene of axis-aligned boxes, each (centre, half extents).
std::unique_ptr<Scene> boxScene(const std::vector<std::pair<Vec3, Vec3>>& boxes) {
  auto scene = std::make_unique<Scene>(EmbreeRayBackend::create(0).value());
  for (const auto& [centre, halfExtents] : boxes) {
    const MeshData box = test::makeBox(halfExtents);
    const MeshId mesh = scene
                            ->addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                                      box.triangleCount())
                            .value();
    Mat4 transform = Mat4::Identity();
    transform.block<3, 1>(0, 3) = centre;
    EXPECT_TRUE(scene->addInstance(mesh, transform, 0).isOk());
  }
  EXPECT_TRUE(scene->commit().isOk());
  return scene;
}

EvaluationRequest straightTrackRequest(const TrackSet& set) {
  EvaluationRequest r =
      makeRequest(set, kSweptSteps, Vec3::Zero(), Vec3(0, 0, 4), scales(1, 1, 1, 1), [](int k) {
        const double u = static_cast<double>(k) / kSweptSteps;
        return Vec3(3, 0, 4 * (3 * u * u - 2 * u * u * u));
      });
  r.wantVisibilityTexture = true;
  return r;
}

// weight(t_k) * dt by the formula of docs/DESIGN.md#costs, written out.
double handWeightDt(const EvaluationRequest& r, int k) {
  const double t = k * r.dt;  // t_k - t_i
  const double sigma = r.costs.decaySigma;
  return (r.costs.decayFloor + (1 - r.costs.decayFloor) * std::exp(-t * t / (2 * sigma * sigma))) *
         r.dt;
}

TEST(CpuTrackEvaluatorSweptCollision, AThinSlabBetweenTwoSamplesCrossesExactlyThoseSteps) {
  // Two 0.1 m and 0.05 m slabs, at z 1.6..1.7 (between z_4 and z_5) and 3.3..3.35
  // (between z_7 and z_8): no camera point is inside either, every target ray misses
  // them, and only the segments of steps 5 and 8 pass through.
  const auto scene = boxScene(
      {{Vec3(0, 0, 1.65), Vec3(0.5, 0.5, 0.05)}, {Vec3(0, 0, 3.325), Vec3(0.5, 0.5, 0.025)}});
  const RaySnapshot& rays = *scene->snapshot()->rays;
  const TrackSet set = TrackSet::sample(3, 1e-9, 1);
  EvaluationRequest request = straightTrackRequest(set);
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;

  const EvaluationResult swept = evaluateOk(evaluator, rays, request);
  const double expectedCollision =
      request.costs.weights.collision * (handWeightDt(request, 5) + handWeightDt(request, 8));
  for (size_t j = 0; j < set.size(); ++j) {
    for (int k = 1; k <= kSweptSteps; ++k) {
      const size_t texel = swept.visibilityTexture.index(j, k);
      EXPECT_EQ(swept.visibilityTexture.crossed[texel], k == 5 || k == 8 ? 1 : 0)
          << "track " << j << " step " << k;
      EXPECT_EQ(swept.visibilityTexture.occluded[texel], 0) << "track " << j << " step " << k;
      EXPECT_EQ(swept.visibilityTexture.collided[texel], 0) << "track " << j << " step " << k;
    }
    EXPECT_NEAR(swept.costs[j].collision, expectedCollision, 1e-12) << j;
    EXPECT_EQ(swept.costs[j].occlusion, 0.0);
  }
  EXPECT_EQ(swept.crossedSteps, 2 * set.size());
  EXPECT_EQ(swept.collidedRays, 0u);
  EXPECT_EQ(swept.rayCount, set.size() * kSweptSteps * (n + 2));
  // Off: no sweep ray, so nothing is crossed and the track goes through for free.
  request.sweptCollision = false;
  const EvaluationResult unswept = evaluateOk(evaluator, rays, request);
  for (size_t j = 0; j < set.size(); ++j) {
    EXPECT_EQ(unswept.costs[j].collision, 0.0);
    EXPECT_EQ(unswept.costs[j].distanceChange, swept.costs[j].distanceChange);
    EXPECT_NEAR(unswept.costs[j].total + expectedCollision, swept.costs[j].total, 1e-12);
  }
  EXPECT_EQ(std::count(unswept.visibilityTexture.crossed.begin(),
                       unswept.visibilityTexture.crossed.end(), uint8_t{1}),
            0);
  EXPECT_EQ(unswept.crossedSteps, 0u);
  EXPECT_EQ(unswept.rayCount, set.size() * kSweptSteps * (n + 1));

  // The pruned path traces the same sweeps in its chunks: bit for bit the same costs.
  request.sweptCollision = true;
  request.wantVisibilityTexture = false;
  request.mode = EvaluationMode::Pruned;
  request.histogramStride = 1;
  const EvaluationResult pruned = evaluateOk(evaluator, rays, request);
  for (size_t j = 0; j < set.size(); ++j) {
    ASSERT_TRUE(pruned.costIsExact(j));
    EXPECT_EQ(pruned.costs[j].collision, swept.costs[j].collision) << j;
    EXPECT_EQ(pruned.costs[j].total, swept.costs[j].total) << j;
  }
  EXPECT_EQ(pruned.crossedSteps, swept.crossedSteps);
  EXPECT_EQ(pruned.rayCount, swept.rayCount);
}

// The camera radius: a wall beside the straight track, 0.1 m from it (closer than the
// 0.2 m radius) over z 1.3..2.7, where camera points 4 to 6 pass. No ray to the target,
// no sweep and no probe meets it; only the clearance rays towards -x do, so exactly
// steps 4 to 6 are crossed, by as much as a sweep hit, and at radius 0 none is. A wall
// 0.3 m away is clear of a 0.2 m camera.
TEST(CpuTrackEvaluatorCameraRadius, AWallCloserThanTheRadiusCrossesThoseSteps) {
  const auto near = boxScene({{Vec3(-0.35, 0, 2.0), Vec3(0.25, 0.5, 0.7)}});
  const auto far = boxScene({{Vec3(-0.55, 0, 2.0), Vec3(0.25, 0.5, 0.7)}});
  const TrackSet set = TrackSet::sample(3, 1e-9, 1);
  EvaluationRequest request = straightTrackRequest(set);
  request.cameraRadius = 0.2f;
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;

  const EvaluationResult grazing = evaluateOk(evaluator, *near->snapshot()->rays, request);
  double expectedCollision = 0;
  for (int k = 4; k <= 6; ++k)
    expectedCollision += request.costs.weights.collision * handWeightDt(request, k);
  for (size_t j = 0; j < set.size(); ++j) {
    for (int k = 1; k <= kSweptSteps; ++k) {
      const size_t texel = grazing.visibilityTexture.index(j, k);
      EXPECT_EQ(grazing.visibilityTexture.crossed[texel], k >= 4 && k <= 6 ? 1 : 0)
          << "track " << j << " step " << k;
      EXPECT_EQ(grazing.visibilityTexture.occluded[texel], 0) << "track " << j << " step " << k;
    }
    EXPECT_NEAR(grazing.costs[j].collision, expectedCollision, 1e-12) << j;
  }
  EXPECT_EQ(grazing.crossedSteps, 3 * set.size());
  EXPECT_EQ(grazing.rayCount, set.size() * kSweptSteps * (n + 2 + kClearanceRays));

  const EvaluationResult clear = evaluateOk(evaluator, *far->snapshot()->rays, request);
  EXPECT_EQ(clear.crossedSteps, 0u);
  request.cameraRadius = 0;
  const EvaluationResult point = evaluateOk(evaluator, *near->snapshot()->rays, request);
  EXPECT_EQ(point.crossedSteps, 0u);
  EXPECT_EQ(point.rayCount, set.size() * kSweptSteps * (n + 2));

  // The pruned path casts the same clearance rays in its chunks: the same costs, bit for bit.
  request.cameraRadius = 0.2f;
  request.wantVisibilityTexture = false;
  request.mode = EvaluationMode::Pruned;
  request.histogramStride = 1;
  const EvaluationResult pruned = evaluateOk(evaluator, *near->snapshot()->rays, request);
  for (size_t j = 0; j < set.size(); ++j) {
    ASSERT_TRUE(pruned.costIsExact(j));
    EXPECT_EQ(pruned.costs[j].total, grazing.costs[j].total) << j;
  }
  EXPECT_EQ(pruned.crossedSteps, grazing.crossedSteps);
}

// The sweep runs on by the radius: a box 0.1 m ahead of the track's last point along
// its motion (z 4.1..5) is reached by step 10's sweep, which ends 0.2 m past z = 4, and
// by its clearance ray towards +z; at radius 0 by neither.
TEST(CpuTrackEvaluatorCameraRadius, TheSweepRunsOnByTheRadius) {
  float from[3] = {0, 0, 3.8f};
  float to[3] = {0, 0, 4.0f};
  sweptEndWithRadius(from, to, 0.2f);
  EXPECT_FLOAT_EQ(to[2], 4.2f);
  EXPECT_EQ(to[0], 0.0f);
  float still[3] = {1, 2, 3};
  sweptEndWithRadius(still, still, 0.2f);  // a step of length 0 keeps its end
  EXPECT_EQ(still[2], 3.0f);
  const auto scene = boxScene({{Vec3(0, 0, 4.55), Vec3(0.5, 0.5, 0.45)}});
  const TrackSet set = TrackSet::sample(2, 1e-9, 1);
  EvaluationRequest request = straightTrackRequest(set);
  request.cameraRadius = 0.2f;
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, *scene->snapshot()->rays, request);
  for (size_t j = 0; j < set.size(); ++j)
    for (int k = 1; k <= kSweptSteps; ++k)
      EXPECT_EQ(result.visibilityTexture.crossed[result.visibilityTexture.index(j, k)],
                k == 10 ? 1 : 0)
          << "track " << j << " step " << k;
  request.cameraRadius = 0;
  EXPECT_EQ(evaluateOk(evaluator, *scene->snapshot()->rays, request).crossedSteps, 0u);
}

TEST(CpuTrackEvaluatorSweptCollision, ACameraInsideABoxCountsEachStepOnce) {
  // A box over z 0.7..2.8 holds camera points 3 to 6: step 3 enters it (its sweep hits,
  // its target rays collide), steps 4 to 6 stay inside (collided rays, no sweep hit),
  // step 7 leaves it (its sweep hits, its camera point outside again). The inside probes
  // of steps 3 to 6 read Collided too, so steps 3 to 7 are crossed.
  const auto scene = boxScene({{Vec3(0, 0, 1.75), Vec3(0.5, 0.5, 1.05)}});
  const RaySnapshot& rays = *scene->snapshot()->rays;
  const TrackSet set = TrackSet::sample(2, 1e-9, 1);
  const EvaluationRequest request = straightTrackRequest(set);
  const int n = request.targetSamples();
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, rays, request);
  double expectedCollision = 0;
  for (int k = 3; k <= 7; ++k)
    expectedCollision += request.costs.weights.collision * handWeightDt(request, k);
  for (size_t j = 0; j < set.size(); ++j) {
    for (int k = 1; k <= kSweptSteps; ++k) {
      const size_t texel = result.visibilityTexture.index(j, k);
      const bool inside = k >= 3 && k <= 6;
      EXPECT_EQ(result.visibilityTexture.collided[texel], inside ? n : 0) << "step " << k;
      EXPECT_EQ(result.visibilityTexture.crossed[texel], k >= 3 && k <= 7 ? 1 : 0) << "step " << k;
    }
    // Steps 3 to 6 are collided and crossed: each counts once, as max(N / N, 1).
    EXPECT_NEAR(result.costs[j].collision, expectedCollision, 1e-12) << j;
  }
  EXPECT_EQ(result.crossedSteps, 5 * set.size());
  EXPECT_EQ(result.collidedRays, 4 * n * set.size());
}
// The inside probe: a box over x -0.5..3.5, y -0.5..0.5, z 0.7..2.8 holds camera points
// 3 to 6 and the whole target sphere (radius 0.4 about (3, 0, 1.75)). From inside, the
// rays to the target cross no face and read Visible, as from a free camera; only the
// probes of steps 3 to 6, which leave through the box's top from within, say the camera
// is inside. The camera points outside see the target behind the box's front faces
// (occluded), and their probes miss the box.
EvaluationRequest targetInBoxRequest(const TrackSet& set) {
  EvaluationRequest r = makeRequest(set, kSweptSteps, Vec3::Zero(), Vec3(0, 0, 4),
                                    scales(1, 1, 1, 1), [](int) { return Vec3(3, 0, 1.75); });
  r.wantVisibilityTexture = true;
  return r;
}
const std::vector<std::pair<Vec3, Vec3>> kBoxAroundTarget = {
    {Vec3(1.5, 0, 1.75), Vec3(2.0, 0.5, 1.05)}};

void expectStepsInsideTheTargetsBoxCollide(const EvaluationResult& result,
                                           const EvaluationRequest& request, size_t tracks,
                                           const std::string& what) {
  SCOPED_TRACE(what);
  const int n = request.targetSamples();
  const CostWeights& w = request.costs.weights;
  const int lastCrossed = request.sweptCollision ? 7 : 6;  // step 7's sweep leaves the box
  double collision = 0, occlusion = 0;
  for (int k = 1; k <= kSweptSteps; ++k) {
    if (k >= 3 && k <= lastCrossed) collision += w.collision * handWeightDt(request, k);
    if (k < 3 || k > 6) occlusion += w.occlusion * handWeightDt(request, k);
  }
  for (size_t j = 0; j < tracks; ++j) {
    for (int k = 1; k <= kSweptSteps; ++k) {
      const size_t texel = result.visibilityTexture.index(j, k);
      const bool inside = k >= 3 && k <= 6;
      EXPECT_EQ(result.visibilityTexture.occluded[texel], inside ? 0 : n) << "step " << k;
      EXPECT_EQ(result.visibilityTexture.collided[texel], 0) << "step " << k;
      EXPECT_EQ(result.visibilityTexture.crossed[texel], k >= 3 && k <= lastCrossed ? 1 : 0)
          << "step " << k;
    }
    // Every step inside counts as fully collided, though no ray to the target collides.
    EXPECT_NEAR(result.costs[j].collision, collision, 1e-12) << j;
    EXPECT_NEAR(result.costs[j].occlusion, occlusion, 1e-12) << j;
  }
  EXPECT_EQ(result.collidedRays, 0u);
  EXPECT_EQ(result.crossedSteps, static_cast<uint64_t>(lastCrossed - 2) * tracks);
  EXPECT_EQ(result.rayCount, tracks * kSweptSteps * request.raysPerStep());
}

TEST(CpuTrackEvaluatorInsideProbe, StepsInsideTheBoxTheTargetStandsInCountAsCollided) {
  const auto scene = boxScene(kBoxAroundTarget);
  const RaySnapshot& rays = *scene->snapshot()->rays;
  EXPECT_EQ(rays.surfaceTopY(), 0.5);
  const TrackSet set = TrackSet::sample(3, 1e-9, 1);
  EvaluationRequest request = targetInBoxRequest(set);
  CpuTrackEvaluator evaluator;
  const EvaluationResult swept = evaluateOk(evaluator, rays, request);
  expectStepsInsideTheTargetsBoxCollide(swept, request, set.size(), "swept");

  // The probe needs no sweep: steps 3 to 6 still count, step 7 (only its sweep hit) not.
  request.sweptCollision = false;
  const EvaluationResult unswept = evaluateOk(evaluator, rays, request);
  expectStepsInsideTheTargetsBoxCollide(unswept, request, set.size(), "not swept");

  // Pruned, at stride 1 and at the default stride: the same probes in its chunks, bit for
  // bit the same costs.
  for (bool sweep : {true, false})
    for (int stride : {1, 4}) {
      SCOPED_TRACE("pruned, stride " + std::to_string(stride) + (sweep ? ", swept" : ""));
      EvaluationRequest exhaustive = targetInBoxRequest(set);
      exhaustive.sweptCollision = sweep;
      exhaustive.wantVisibilityTexture = false;
      const EvaluationResult e = evaluateOk(evaluator, rays, exhaustive);
      EvaluationRequest pruned = exhaustive;
      pruned.mode = EvaluationMode::Pruned;
      pruned.histogramStride = stride;
      const EvaluationResult p = evaluateOk(evaluator, rays, pruned);
      for (size_t j = 0; j < set.size(); ++j) {
        ASSERT_TRUE(p.costIsExact(j));
        EXPECT_EQ(p.costs[j].collision, e.costs[j].collision) << j;
        EXPECT_EQ(p.costs[j].total, e.costs[j].total) << j;
      }
      EXPECT_EQ(p.crossedSteps, e.crossedSteps);
      EXPECT_EQ(p.rayCount, e.rayCount);
    }
}

// A box like it, 4 m tall, as the one motion slice of an empty scene (every 0.5 s step
// traces it): each step's probe is traced against the slice with its target rays, and
// ends above the slice's top (y = 2, higher than the 1 m of clearance above the camera
// point that the empty scene's top would leave), so steps 3 to 6 still read inside.
TEST(CpuTrackEvaluatorInsideProbe, AStepTracesItsProbeAgainstItsMotionSlice) {
  const auto empty = boxScene({});
  const auto slice = boxScene({{Vec3(1.5, 0, 1.75), Vec3(2.0, 2.0, 1.05)}});
  EXPECT_EQ(empty->snapshot()->rays->surfaceTopY(), -std::numeric_limits<double>::infinity());
  const TrackSet set = TrackSet::sample(3, 1e-9, 1);
  EvaluationRequest request = targetInBoxRequest(set);
  request.motionSlices = {slice->snapshot()->rays};
  for (int k = 1; k <= kSweptSteps; ++k) ASSERT_EQ(request.motionSliceOfStep(k), 1);
  CpuTrackEvaluator evaluator;
  const EvaluationResult result = evaluateOk(evaluator, *empty->snapshot()->rays, request);
  expectStepsInsideTheTargetsBoxCollide(result, request, set.size(), "slice");
}
#else
TEST(CpuTrackEvaluatorSweptCollision, NeedsEmbree) {
  GTEST_SKIP() << "needs the Embree backend (CINETRACK_WITH_EMBREE) for its slab scenes";
}
#endif

// Motion slices: each step's target and sweep rays are classified against the slice
// nearest its time (0.05 s steps, 0.125 s slices: step k traces round(0.4 k), the scene
// itself for k = 1, the last of the six slices from step 14 on), in the exhaustive and
// the pruned evaluation alike.
TEST(CpuTrackEvaluator, EachStepTracesTheMotionSliceOfItsTime) {
  const int steps = 30;
  const TrackSet set = TrackSet::sample(60, 5.0, 4);
  EvaluationRequest request = makeOffAxisRequest(set, steps);
  request.dt = 0.05;  // a 1.5 s horizon
  request.wantVisibilityTexture = true;
  for (uint64_t salt = 1; salt <= 6; ++salt)
    request.motionSlices.push_back(std::make_shared<HashSnapshot>(salt));
  EXPECT_EQ(request.motionSliceOfStep(1), 0);
  EXPECT_EQ(request.motionSliceOfStep(4), 2);  // 0.2 s: 1.6 slices
  EXPECT_EQ(request.motionSliceOfStep(14), 6);
  EXPECT_EQ(request.motionSliceOfStep(30), 6);
  const auto runs = request.motionSliceRuns();
  ASSERT_EQ(runs.size(), 7u);  // slices 0 to 6, each over consecutive steps
  EXPECT_EQ(runs[2].first, 4);
  EXPECT_EQ(runs[2].last, 6);
  EXPECT_EQ(runs[6].first, 14);
  EXPECT_EQ(runs[6].last, 30);
  const HashSnapshot scene;
  CpuTrackEvaluator evaluator;
  ASSERT_TRUE(evaluator.tracesMotionSlices());
  const EvaluationResult a = evaluateOk(evaluator, scene, request);
  ASSERT_EQ(a.visibilityTexture.occluded.size(), set.size() * steps);

  std::vector<int> stepsPerSlice(7, 0);
  for (size_t j = 0; j < set.size(); ++j) {
    const WorldTrack track = WorldTrack::fromRequest(request, j);
    for (int k = 1; k <= steps; ++k) {
      const uint64_t salt = static_cast<uint64_t>(request.motionSliceOfStep(k));
      if (j == 0) ++stepsPerSlice[salt];
      const auto [occluded, collided, crossed] = referenceStep(request, track, k, salt);
      const size_t texel = a.visibilityTexture.index(j, k);
      ASSERT_EQ(a.visibilityTexture.occluded[texel], occluded) << j << " " << k;
      ASSERT_EQ(a.visibilityTexture.collided[texel], collided) << j << " " << k;
      ASSERT_EQ(a.visibilityTexture.crossed[texel], crossed ? 1 : 0) << j << " " << k;
    }
  }
  EXPECT_EQ(stepsPerSlice, (std::vector<int>{1, 2, 3, 2, 3, 2, 17}));

  // Pruned at stride 1, every target ray is traced in phase one, each against its step's
  // slice: the exhaustive histograms. Tracks traced to the end cost what they cost
  // exhaustively, bit for bit, and the choice is the same.
  request.wantVisibilityTexture = false;
  const EvaluationResult exhaustive = evaluateOk(evaluator, scene, request);
  request.mode = EvaluationMode::Pruned;
  request.histogramStride = 1;
  const EvaluationResult pruned = evaluateOk(evaluator, scene, request);
  EXPECT_EQ(pruned.bestTrack, exhaustive.bestTrack);
  EXPECT_EQ(pruned.histograms.fail, exhaustive.histograms.fail);
  EXPECT_EQ(pruned.histograms.success, exhaustive.histograms.success);
  EXPECT_EQ(pruned.occludedRays, exhaustive.occludedRays);
  EXPECT_LT(pruned.rayCount, exhaustive.rayCount) << "some tracks' crossing rays are saved";
  size_t exact = 0;
  for (size_t j = 0; j < set.size(); ++j) {
    if (!pruned.costIsExact(j)) {
      EXPECT_LE(pruned.costs[j].total, exhaustive.costs[j].total) << "a bound, track " << j;
      continue;
    }
    ++exact;
    EXPECT_EQ(pruned.costs[j].total, exhaustive.costs[j].total) << j;
  }
  EXPECT_GE(exact, 5u);

  // The same request without slices traces the scene at every step: other textures.
  request.motionSlices.clear();
  request.mode = EvaluationMode::Exhaustive;
  const EvaluationResult frozen = evaluateOk(evaluator, scene, request);
  size_t differing = 0;
  for (size_t j = 0; j < set.size(); ++j)
    differing += frozen.costs[j].total != exhaustive.costs[j].total;
  EXPECT_GT(differing, set.size() / 2);

  request.motionSlices = {nullptr};
  const Result<EvaluationResult> refused = evaluator.evaluate(scene, request);
  ASSERT_FALSE(refused.isOk());
  EXPECT_NE(refused.status().message().find("motionSlices"), std::string::npos);
}

TEST(TrackCostAccumulator, ACrossedStepCountsAsEveryRayCollided) {
  CostParameters parameters;
  parameters.weights = {0, 1, 0, 0, 0, 0};
  TrackCostAccumulator a(parameters, 20), b(parameters, 20);
  a.start(Vec3(3, 0, 0));
  b.start(Vec3(3, 0, 0));
  a.addStep(Vec3(3, 0, 0), 0, 5, true, 0.1);  // 5 of 20 collided, and crossed: 1
  b.addStep(Vec3(3, 0, 0), 0, 20, false, 0.1);
  a.addStep(Vec3(3, 0, 0), 0, 5, false, 0.1);  // not crossed: 5 / 20
  b.addStep(Vec3(3, 0, 0), 0, 5, 0.1);
  EXPECT_EQ(a.finish(0).collision, b.finish(0).collision);
  EXPECT_NEAR(a.finish(0).collision, 0.1 + 0.025, 1e-15);
  EXPECT_EQ(TrackCostAccumulator::collisionCount(3, true, 20), 20);
  EXPECT_EQ(TrackCostAccumulator::collisionCount(3, false, 20), 3);
}

TEST(EvaluationRequest, FromConfigTakesEveryScoringSetting) {
  PlannerConfig config;
  config.tracks.steps = 40;
  config.tracks.horizonS = 4.0;
  config.target.samples = 12;
  config.target.radiusM = 0.5;
  config.evaluation.rayEpsilonM = 3e-4;
  config.evaluation.continuity = Continuity::C1;
  config.adaptiveScale.resolution = 16;
  config.costs.weights.collision = 0.7;
  config.evaluation.sweptCollision = false;
  config.evaluation.cameraRadiusM = 0.35;
  const EvaluationRequest r = EvaluationRequest::fromConfig(config);
  EXPECT_EQ(r.steps, 40);
  EXPECT_DOUBLE_EQ(r.dt, 0.1);
  EXPECT_DOUBLE_EQ(r.horizon(), 4.0);
  ASSERT_EQ(r.targetSamples(), 12);
  for (const Vec3& s : r.sampleOffsets) EXPECT_NEAR(s.norm(), 0.5, 1e-12);
  EXPECT_EQ(r.rayEpsilon, 3e-4f);
  EXPECT_EQ(r.continuity, Continuity::C1);
  EXPECT_EQ(r.histogramResolution, 16);
  EXPECT_DOUBLE_EQ(r.costs.weights.collision, 0.7);
  EXPECT_DOUBLE_EQ(r.costs.decaySigma, 1.0);
  EXPECT_TRUE(r.firstPlan);
  EXPECT_FALSE(r.sweptCollision);
  EXPECT_EQ(r.cameraRadius, 0.35f);
  // The 12 target rays, the inside probe and the 14 clearance rays.
  EXPECT_EQ(r.raysPerStep(), 27);
  EXPECT_TRUE(EvaluationRequest::fromConfig(PlannerConfig{}).sweptCollision);
  EXPECT_EQ(EvaluationRequest::fromConfig(PlannerConfig{}).cameraRadius, 0.2f);
  config.evaluation.cameraRadiusM = 0;
  EXPECT_EQ(EvaluationRequest::fromConfig(config).raysPerStep(), 13);
}

}  // namespace
}  // namespace cinetrack
