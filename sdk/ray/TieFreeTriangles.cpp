// SPDX-License-Identifier: MIT
#include "sdk/ray/TieFreeTriangles.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "sdk/prediction/CapsuleTriangle.h"

namespace cinetrack {
namespace {

// The squared distance between segments p1q1 and p2q2.
double segmentDistanceSquared(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  Vec3 onFirst, onSecond;
  closestBetweenSegments(p1, q1, p2, q2, onFirst, onSecond);
  return (onFirst - onSecond).squaredNorm();
}

// Whether segment pq crosses triangle abc (boundaries included). A segment in the
// triangle's plane is not counted: the edge and corner distances see it.
bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                            const Vec3& c) {
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) <= 1e-300) return false;
  const double inv = 1.0 / det;
  const Vec3 s = p - a;
  const double u = s.dot(h) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qv = s.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(qv) * inv;
  return t >= 0.0 && t <= 1.0;
}

// A convex polygon of at most four corners: a triangle clipped by one plane.
struct ClippedPolygon {
  std::array<Vec3, 4> corners;
  int count = 0;
};

// The part of triangle t on the solid side of the plane n.x = offset (n the outward unit
// normal), with kTieFreePlaneSlack of the plane counted as behind it.
ClippedPolygon clipBehindPlane(const TriangleCorners& t, const Vec3& n, double offset) {
  ClippedPolygon out;
  for (int i = 0; i < 3; ++i) {
    const Vec3& a = t[i];
    const Vec3& b = t[(i + 1) % 3];
    const double da = n.dot(a) - offset - kTieFreePlaneSlack;
    const double db = n.dot(b) - offset - kTieFreePlaneSlack;
    if (da <= 0.0) out.corners[out.count++] = a;
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0))
      out.corners[out.count++] = a + (b - a) * (da / (da - db));
  }
  return out;
}

// The fan of triangles that covers a clipped polygon; a point or a segment (a triangle
// that only touches the plane) is one degenerate triangle.
int fanOf(const ClippedPolygon& p, std::array<TriangleCorners, 2>& fan) {
  if (p.count < 3) {
    fan[0] = {p.corners[0], p.corners[p.count - 1], p.corners[p.count - 1]};
    return 1;
  }
  for (int i = 1; i + 1 < p.count; ++i) fan[i - 1] = {p.corners[0], p.corners[i], p.corners[i + 1]};
  return p.count - 2;
}

// Whether some axis separates two non-empty polygons by more than gap: their projections
// on the line between their centroids, or on either plane's normal, stay that far apart.
// A cheap lower bound that settles most neighbours of a dense mesh before the exact test.
bool separatedBeyond(const ClippedPolygon& p, const ClippedPolygon& q, const Vec3& pNormal,
                     const Vec3& qNormal, double gap) {
  Vec3 pCentre = Vec3::Zero(), qCentre = Vec3::Zero();
  for (int i = 0; i < p.count; ++i) pCentre += p.corners[i];
  for (int i = 0; i < q.count; ++i) qCentre += q.corners[i];
  pCentre /= p.count;
  qCentre /= q.count;
  const Vec3 between = qCentre - pCentre;
  const double length = between.norm();
  const Vec3 axes[3] = {length > 0.0 ? Vec3(between / length) : pNormal, pNormal, qNormal};
  for (const Vec3& axis : axes) {
    double pLo = std::numeric_limits<double>::infinity(), pHi = -pLo, qLo = pLo, qHi = -pLo;
    for (int i = 0; i < p.count; ++i) {
      const double d = axis.dot(p.corners[i]);
      pLo = std::min(pLo, d);
      pHi = std::max(pHi, d);
    }
    for (int i = 0; i < q.count; ++i) {
      const double d = axis.dot(q.corners[i]);
      qLo = std::min(qLo, d);
      qHi = std::max(qHi, d);
    }
    if (qLo - pHi > gap || pLo - qHi > gap) return true;
  }
  return false;
}

// The distance between two non-empty clipped polygons.
double polygonDistance(const ClippedPolygon& p, const ClippedPolygon& q) {
  std::array<TriangleCorners, 2> pFan, qFan;
  const int pCount = fanOf(p, pFan), qCount = fanOf(q, qFan);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < pCount; ++i)
    for (int j = 0; j < qCount; ++j) best = std::min(best, triangleDistance(pFan[i], qFan[j]));
  return best;
}

// What the pair test needs of one triangle.
struct TieFace {
  TriangleCorners corners;
  TriangleCorners inset;
  bool hasInset = false;
  Vec3 normal = Vec3::Zero();  // unit, outward
  double offset = 0.0;         // normal . x on the plane
};

TieFace tieFaceOf(const TriangleCorners& corners) {
  TieFace face;
  face.corners = corners;
  const Vec3 cross = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
  const double length = cross.norm();
  if (!(length > 0.0) || !std::isfinite(length)) return face;
  face.normal = cross / length;
  face.offset = face.normal.dot(corners[0]);
  face.hasInset = insetTriangle(corners, kTieFreeInset, face.inset);
  return face;
}

// Parallel and of the same facing, within float rounding of one plane's normal: no ray
// meets one of them from the front and the other from the back.
constexpr double kSameFacingDot = 1.0 - 1e-12;

// Whether t and u may tie away from their edges (see the header).
bool mayTie(const TieFace& t, const TieFace& u) {
  // A sliver is within the inset of its edges everywhere.
  if (!t.hasInset || !u.hasInset) return false;
  if (t.normal.dot(u.normal) >= kSameFacingDot) return false;
  const ClippedPolygon tBehindU = clipBehindPlane(t.inset, u.normal, u.offset);
  if (tBehindU.count == 0) return false;
  const ClippedPolygon uBehindT = clipBehindPlane(u.inset, t.normal, t.offset);
  if (uBehindT.count == 0) return false;
  if (separatedBeyond(tBehindU, uBehindT, t.normal, u.normal, kTieFreeClearance)) return false;
  return polygonDistance(tBehindU, uBehindT) <= kTieFreeClearance;
}

Eigen::AlignedBox3d boundsOf(const TriangleCorners& t) {
  Eigen::AlignedBox3d box(t[0]);
  box.extend(t[1]);
  box.extend(t[2]);
  return box;
}

// The occupied cells of a uniform grid of one cell size, as sorted (cell key, triangle)
// entries: every triangle of the list whose box reaches the cell.
class CellList {
 public:
  static constexpr int64_t kMaxCellsPerTriangle = 64;

  CellList(const Vec3& origin, double cell) : origin_(origin), cell_(cell) {}

  // How many cells box reaches.
  int64_t cellsOf(const Eigen::AlignedBox3d& box) const {
    const auto lo = cellOf(box.min()), hi = cellOf(box.max());
    return int64_t{hi[0] - lo[0] + 1} * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
  }
  void add(uint32_t t, const Eigen::AlignedBox3d& box) {
    forEachCell(box, [&](int64_t key) { entries_.emplace_back(key, t); });
  }
  void seal() { std::sort(entries_.begin(), entries_.end()); }

  // Where each occupied cell's entries begin, and the end.
  std::vector<size_t> cellStarts() const {
    std::vector<size_t> starts;
    for (size_t i = 0; i < entries_.size(); ++i)
      if (i == 0 || entries_[i].first != entries_[i - 1].first) starts.push_back(i);
    starts.push_back(entries_.size());
    return starts;
  }

  // visit(t, u) once for every pair of the list whose boxes overlap, in the cells
  // [firstCell, lastCell) of cellStarts().
  template <typename Visit>
  void forEachPair(const std::vector<size_t>& starts, size_t firstCell, size_t lastCell,
                   const std::vector<Eigen::AlignedBox3d>& boxes, Visit&& visit) const {
    for (size_t cell = firstCell; cell < lastCell; ++cell) {
      const size_t begin = starts[cell], end = starts[cell + 1];
      for (size_t i = begin; i < end; ++i)
        for (size_t j = i + 1; j < end; ++j) {
          const uint32_t t = entries_[i].second, u = entries_[j].second;
          if (boxes[t].intersects(boxes[u]) &&
              isCanonical(boxes[t], boxes[u], entries_[begin].first))
            visit(t, u);
        }
    }
  }

  // visit(u) once for every triangle u of the list whose box overlaps box.
  template <typename Visit>
  void forEachOverlapping(const Eigen::AlignedBox3d& box,
                          const std::vector<Eigen::AlignedBox3d>& boxes, Visit&& visit) const {
    forEachCell(box, [&](int64_t key) {
      auto it =
          std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(key, uint32_t{0}));
      for (; it != entries_.end() && it->first == key; ++it)
        if (boxes[it->second].intersects(box) && isCanonical(boxes[it->second], box, key))
          visit(it->second);
    });
  }

 private:
  // A pair that shares several cells is visited in one: the cell of its overlap's corner.
  bool isCanonical(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b, int64_t key) const {
    return keyOf(cellOf(a.min().cwiseMax(b.min()))) == key;
  }
  template <typename Visit>
  void forEachCell(const Eigen::AlignedBox3d& box, Visit&& visit) const {
    const auto lo = cellOf(box.min()), hi = cellOf(box.max());
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) visit(keyOf({x, y, z}));
  }
  std::array<int64_t, 3> cellOf(const Vec3& p) const {
    std::array<int64_t, 3> c{};
    for (int axis = 0; axis < 3; ++axis)
      c[axis] = std::clamp(static_cast<int64_t>(std::floor((p[axis] - origin_[axis]) / cell_)),
                           int64_t{0}, kAxisCells - 1);
    return c;
  }
  static int64_t keyOf(const std::array<int64_t, 3>& c) {
    return (c[0] * kAxisCells + c[1]) * kAxisCells + c[2];
  }

  static constexpr int64_t kAxisCells = int64_t{1} << 20;
  Vec3 origin_;
  double cell_;
  std::vector<std::pair<int64_t, uint32_t>> entries_;
};

double medianExtent(const std::vector<Eigen::AlignedBox3d>& boxes,
                    const std::vector<uint32_t>& of) {
  std::vector<double> extents;
  extents.reserve(of.size());
  for (uint32_t t : of) extents.push_back(boxes[t].sizes().maxCoeff());
  if (extents.empty()) return 1.0;
  std::nth_element(extents.begin(), extents.begin() + extents.size() / 2, extents.end());
  return extents[extents.size() / 2];
}

// Runs work(first, last) over [0, count) in tasks of the pool, or at once without one.
template <typename Work>
void forRanges(WorkerPool* pool, size_t count, Work&& work) {
  if (!pool || count < 2) {
    work(size_t{0}, count);
    return;
  }
  const uint32_t tasks = tasksFor(*pool, count);
  pool->parallelFor(tasks, [&](uint32_t task) {
    const TaskItems items = itemsOfTask(task, tasks, count);
    work(items.first, items.last);
  });
}

// Every pair of triangles whose boxes (grown by the clearance) overlap, once: two grids,
// one a median triangle wide and one a median of the triangles too large for it, so that
// a level's long walls and a dense mesh's small triangles each sit in cells of their own
// size; what is too large for both (a floor) is tested against every triangle. visit may
// run on several threads at once.
template <typename Visit>
void forEachContactPair(const std::vector<Eigen::AlignedBox3d>& boxes, WorkerPool* pool,
                        Visit&& visit) {
  if (boxes.empty()) return;
  Eigen::AlignedBox3d all;
  for (const auto& box : boxes) all.extend(box);
  const double span = all.sizes().maxCoeff();
  auto cellFor = [&](double median) {
    return std::max({median, span / double(int64_t{1} << 19), 1e-6});
  };
  std::vector<uint32_t> everything(boxes.size());
  for (uint32_t t = 0; t < boxes.size(); ++t) everything[t] = t;
  CellList fine(all.min(), cellFor(medianExtent(boxes, everything)));
  std::vector<uint32_t> large;
  std::vector<uint8_t> inFine(boxes.size(), 0);
  for (uint32_t t = 0; t < boxes.size(); ++t) {
    inFine[t] = fine.cellsOf(boxes[t]) <= CellList::kMaxCellsPerTriangle;
    if (inFine[t])
      fine.add(t, boxes[t]);
    else
      large.push_back(t);
  }
  fine.seal();
  CellList coarse(all.min(), cellFor(medianExtent(boxes, large)));
  std::vector<uint32_t> huge;
  for (uint32_t t : large) {
    if (coarse.cellsOf(boxes[t]) <= CellList::kMaxCellsPerTriangle)
      coarse.add(t, boxes[t]);
    else
      huge.push_back(t);
  }
  coarse.seal();
  for (const CellList* list : {&fine, &coarse}) {
    const std::vector<size_t> starts = list->cellStarts();
    forRanges(pool, starts.size() - 1, [&](size_t first, size_t last) {
      list->forEachPair(starts, first, last, boxes, visit);
    });
  }
  forRanges(pool, boxes.size(), [&](size_t first, size_t last) {
    for (size_t t = first; t < last; ++t)
      if (inFine[t])
        coarse.forEachOverlapping(boxes[t], boxes,
                                  [&](uint32_t u) { visit(static_cast<uint32_t>(t), u); });
  });
  std::vector<uint8_t> isHuge(boxes.size(), 0);
  for (uint32_t t : huge) isHuge[t] = 1;
  for (uint32_t t : huge)
    forRanges(pool, boxes.size(), [&](size_t first, size_t last) {
      for (size_t u = first; u < last; ++u) {
        if (u == t || (isHuge[u] && u < t)) continue;
        if (boxes[t].intersects(boxes[u])) visit(t, static_cast<uint32_t>(u));
      }
    });
}

}  // namespace

double triangleDistance(const TriangleCorners& a, const TriangleCorners& b) {
  for (int i = 0; i < 3; ++i) {
    if (segmentCrossesTriangle(a[i], a[(i + 1) % 3], b[0], b[1], b[2])) return 0.0;
    if (segmentCrossesTriangle(b[i], b[(i + 1) % 3], a[0], a[1], a[2])) return 0.0;
  }
  // A degenerate triangle (a clipped sliver) may give no corner-to-face distance (NaN,
  // which std::min passes over); its edges give the distance then.
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    best = std::min(best, (a[i] - closestOnTriangle(a[i], b[0], b[1], b[2])).squaredNorm());
    best = std::min(best, (b[i] - closestOnTriangle(b[i], a[0], a[1], a[2])).squaredNorm());
    for (int j = 0; j < 3; ++j)
      best = std::min(best, segmentDistanceSquared(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3]));
  }
  return std::sqrt(best);
}

bool mayTieAwayFromEdges(const TriangleCorners& t, const TriangleCorners& u) {
  return mayTie(tieFaceOf(t), tieFaceOf(u));
}

bool insetTriangle(const TriangleCorners& t, double inset, TriangleCorners& out) {
  const double opposite[3] = {(t[1] - t[2]).norm(), (t[2] - t[0]).norm(), (t[0] - t[1]).norm()};
  const double perimeter = opposite[0] + opposite[1] + opposite[2];
  const double area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
  if (!(perimeter > 0.0)) return false;
  const double inradius = 2.0 * area / perimeter;
  if (!(inradius > inset)) return false;
  const Vec3 incentre = (opposite[0] * t[0] + opposite[1] * t[1] + opposite[2] * t[2]) / perimeter;
  const double scale = (inradius - inset) / inradius;
  for (int i = 0; i < 3; ++i) out[i] = incentre + scale * (t[i] - incentre);
  return true;
}

std::vector<uint8_t> markTieFreeTriangles(const double* positions, size_t vertexCount,
                                          const uint32_t* indices, size_t triangleCount,
                                          WorkerPool* pool) {
  std::vector<TieFace> faces(triangleCount);
  std::vector<Eigen::AlignedBox3d> grown(triangleCount);
  // Written from several tasks at once: a flag only ever goes from 1 to 0, so the result
  // does not depend on the order.
  std::unique_ptr<std::atomic<uint8_t>[]> tieFree(new std::atomic<uint8_t>[triangleCount]);
  forRanges(pool, triangleCount, [&](size_t first, size_t last) {
    for (size_t t = first; t < last; ++t) {
      TriangleCorners corners;
      bool valid = true;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = indices[3 * t + k];
        valid = valid && v < vertexCount;
        corners[k] = valid ? Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2])
                           : Vec3::Zero();
        valid = valid && corners[k].allFinite();
      }
      if (valid) faces[t] = tieFaceOf(corners);
      tieFree[t].store(faces[t].hasInset ? 1 : 0, std::memory_order_relaxed);
      // A triangle that cannot be traced still gets a box, so the grid stays finite.
      grown[t] = valid ? boundsOf(corners) : Eigen::AlignedBox3d(Vec3::Zero(), Vec3::Zero());
      grown[t].min().array() -= kTieFreeClearance;
      grown[t].max().array() += kTieFreeClearance;
    }
  });
  forEachContactPair(grown, pool, [&](uint32_t t, uint32_t u) {
    if (!tieFree[t].load(std::memory_order_relaxed) && !tieFree[u].load(std::memory_order_relaxed))
      return;
    if (!mayTie(faces[t], faces[u])) return;
    tieFree[t].store(0, std::memory_order_relaxed);
    tieFree[u].store(0, std::memory_order_relaxed);
  });
  std::vector<uint8_t> out(triangleCount);
  for (size_t t = 0; t < triangleCount; ++t) out[t] = tieFree[t].load(std::memory_order_relaxed);
  return out;
}

}  // namespace cinetrack
