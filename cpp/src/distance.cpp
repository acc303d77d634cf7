#include "kinstack/distance.hpp"

#include <algorithm>
#include <cmath>

namespace kinstack {

namespace {
double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }
}  // namespace

void closestSegmentSegment(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& q2, double& s, double& t) noexcept {
  // Ericson, Real-Time Collision Detection, 5.1.9, with overlapping parallel segments resolved
  // to the middle of the overlap.
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double tiny = 1e-24;
  if (a <= tiny && e <= tiny) {
    s = t = 0.0;
    return;
  }
  if (a <= tiny) {
    s = 0.0;
    t = clamp01(f / e);
    return;
  }
  const double c = d1.dot(r);
  if (e <= tiny) {
    t = 0.0;
    s = clamp01(-c / a);
    return;
  }
  const double b = d1.dot(d2), denom = a * e - b * b;
  if (denom <= 1e-12 * a * e) {  // parallel
    const double t0 = -c / a, t1 = (b - c) / a;  // p2 and q2 in the parameter of segment 1
    const double lo = std::max(0.0, std::min(t0, t1)), hi = std::min(1.0, std::max(t0, t1));
    if (lo <= hi) {
      s = 0.5 * (lo + hi);
      t = clamp01((b * s + f) / e);
      return;
    }
    s = std::max(t0, t1) < 0.0 ? 0.0 : 1.0;
    t = clamp01((b * s + f) / e);
    s = clamp01((b * t - c) / a);
    return;
  }
  s = clamp01((b * f - c * e) / denom);
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = clamp01(-c / a);
  } else if (t > 1.0) {
    t = 1.0;
    s = clamp01((b - c) / a);
  }
}

ClosestPair closestPair(const WorldCore& A, const WorldCore& B, const Eigen::Vector3d& fallback) noexcept {
  ClosestPair out;
  if (B.kind == WorldCore::Kind::Plane) {
    // Signed height of each end above the plane; the lower end is the closest (deepest) point,
    // the middle when the segment is parallel to the plane.
    const double ha = B.normal.dot(A.a) - B.offset, hb = B.normal.dot(A.b) - B.offset;
    Eigen::Vector3d c;
    double h;
    if (std::abs(ha - hb) <= 1e-12 * std::max(1.0, std::abs(ha))) {
      c = 0.5 * (A.a + A.b);
      h = 0.5 * (ha + hb);
    } else if (ha < hb) {
      c = A.a;
      h = ha;
    } else {
      c = A.b;
      h = hb;
    }
    out.normal = B.normal;
    out.distance = h - A.radius;
    out.point_a = c - A.radius * B.normal;
    out.point_b = c - h * B.normal;
    return out;
  }
  double s = 0.0, t = 0.0;
  closestSegmentSegment(A.a, A.b, B.a, B.b, s, t);
  const Eigen::Vector3d ca = A.a + s * (A.b - A.a), cb = B.a + t * (B.b - B.a);
  const Eigen::Vector3d r = ca - cb;
  const double dc = r.norm();
  out.normal = dc > 1e-12 ? Eigen::Vector3d(r / dc) : fallback;
  out.distance = dc - A.radius - B.radius;
  out.point_a = ca - A.radius * out.normal;
  out.point_b = cb + B.radius * out.normal;
  return out;
}

}  // namespace kinstack
