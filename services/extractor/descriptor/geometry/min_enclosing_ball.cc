#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace radish {
namespace {

// A point is outside the current ball only if |p - c|^2 > r^2 (1 + this).
// Without a margin, points on the boundary (cospherical sets, mesh vertices
// on a sphere) are pushed on rounding noise alone, and a pushed point that is
// also near the support's affine hull moves the centre by noise / distance.
constexpr double kOutsideTolerance = 1e-13;

// A pushed point whose component orthogonal to the support's affine hull is
// below this fraction of its distance from the first support point is
// rejected: it is (numerically) in the hull, so no ball has it and the
// support on its boundary with a centre anywhere near the current one.
constexpr double kAffineTolerance = 1e-10;

// The support set of the current ball: up to 4 points on its boundary, held
// as q0 plus an orthogonal basis of the directions to the others, so that
// each push updates the centre in O(1) (Gärtner's Miniball_b).
class SupportBall {
 public:
  int size() const { return size_; }
  const Vec3& center() const { return center_; }
  double squared_radius() const { return squared_radius_; }

  // True when p lies outside the current ball by more than the margin.
  bool IsOutside(const Vec3& p) const { return Excess(p) > Margin(); }
  double Excess(const Vec3& p) const {
    return SquaredNorm(p - center_) - squared_radius_;
  }
  double Margin() const {
    return squared_radius_ > 0 ? kOutsideTolerance * squared_radius_ : 0;
  }

  // Makes the current ball the smallest one with the support points and p on
  // its boundary. Returns false (and changes nothing) if p is numerically in
  // the affine hull of the support points.
  bool Push(const Vec3& p) {
    if (size_ == 0) {
      q0_ = p;
      centers_[0] = p;
      squared_radii_[0] = 0;
    } else {
      const Vec3 d = p - q0_;
      Vec3 v = d;
      // Modified Gram-Schmidt, twice ("twice is enough"): a near-degenerate
      // support must not leave a spurious orthogonal component.
      for (int pass = 0; pass < 2; ++pass) {
        for (int i = 1; i < size_; ++i) {
          v = v - (Dot(basis_[i], v) / basis_norm2_[i]) * basis_[i];
        }
      }
      const double norm2 = SquaredNorm(v);
      if (!(norm2 > kAffineTolerance * kAffineTolerance * SquaredNorm(d))) {
        return false;
      }
      // The new centre moves from the previous support's circumcentre along
      // v until p is as far from it as the support points are.
      const Vec3& c = centers_[size_ - 1];
      const double e = SquaredNorm(p - c) - squared_radii_[size_ - 1];
      const double f = e / (2 * norm2);
      basis_[size_] = v;
      basis_norm2_[size_] = norm2;
      centers_[size_] = c + f * v;
      squared_radii_[size_] = squared_radii_[size_ - 1] + e * f / 2;
    }
    center_ = centers_[size_];
    squared_radius_ = squared_radii_[size_];
    ++size_;
    return true;
  }

  // Drops the last support point from the support set. The current ball is
  // kept: Welzl's recursion reads it after returning (see MoveToFrontSolver).
  void Pop() { --size_; }

 private:
  int size_ = 0;
  Vec3 q0_;
  Vec3 basis_[4];
  double basis_norm2_[4] = {};
  Vec3 centers_[4];
  double squared_radii_[4] = {};
  Vec3 center_;
  double squared_radius_ = -1;  // No ball yet: every point is outside.
};

// Gärtner's move-to-front Welzl recursion and pivoting over an index list.
class MoveToFrontSolver {
 public:
  explicit MoveToFrontSolver(std::span<const Vec3> points)
      : points_(points),
        end_(static_cast<int>(points.size())),
        next_(points.size() + 1),
        prev_(points.size() + 1) {
    // A circular doubly-linked list with sentinel end_, in input order.
    const int n = end_ + 1;
    for (int i = 0; i < n; ++i) {
      next_[i] = (i + 1) % n;
      prev_[i] = (i + n - 1) % n;
    }
  }

  const SupportBall& ball() const { return ball_; }

  // pivot_mb: start from the first point, then repeatedly force the point
  // farthest outside onto the boundary of the ball of the current support.
  // Stops when nothing is outside, or when the radius fails to grow (which
  // only rounding can cause; it would otherwise cycle).
  void Solve() {
    if (end_ == 0) return;
    int t = next_[Begin()];
    MoveToFrontBall(t);
    while (true) {
      int pivot = end_;
      double max_excess = ball_.Margin();
      for (int k = t; k != end_; k = next_[k]) {
        const double e = ball_.Excess(points_[k]);
        if (e > max_excess) {
          max_excess = e;
          pivot = k;
        }
      }
      if (pivot == end_) return;
      t = support_end_;
      if (t == pivot) t = next_[t];
      const double old_squared_radius = ball_.squared_radius();
      ball_.Push(points_[pivot]);  // Always accepted: the support is empty.
      MoveToFrontBall(support_end_);
      ball_.Pop();
      MoveToFront(pivot);
      if (!(ball_.squared_radius() > old_squared_radius)) return;
    }
  }

 private:
  int Begin() const { return next_[end_]; }

  // mtf_mb: the smallest ball of the points before `stop` with the current
  // support on its boundary. Afterwards [Begin(), support_end_) holds the
  // points that, with the support, determine it.
  void MoveToFrontBall(int stop) {
    support_end_ = Begin();
    if (ball_.size() == 4) return;
    for (int k = Begin(); k != stop;) {
      const int j = k;
      k = next_[k];
      if (ball_.IsOutside(points_[j]) && ball_.Push(points_[j])) {
        MoveToFrontBall(j);
        ball_.Pop();
        MoveToFront(j);
      }
    }
  }

  void MoveToFront(int j) {
    if (support_end_ == j) support_end_ = next_[j];
    if (Begin() == j) return;
    next_[prev_[j]] = next_[j];
    prev_[next_[j]] = prev_[j];
    const int first = Begin();
    next_[j] = first;
    prev_[j] = end_;
    prev_[first] = j;
    next_[end_] = j;
  }

  std::span<const Vec3> points_;
  int end_;
  std::vector<int> next_;
  std::vector<int> prev_;
  int support_end_ = 0;
  SupportBall ball_;
};

}  // namespace

Ball MinEnclosingBall(std::span<const Vec3> points) {
  if (points.empty()) return Ball{};
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  const Vec3 shift = 0.5 * (lo + hi);
  std::vector<Vec3> shifted(points.size());
  for (size_t i = 0; i < points.size(); ++i) shifted[i] = points[i] - shift;

  MoveToFrontSolver solver(shifted);
  solver.Solve();
  const Vec3 center = solver.ball().center() + shift;
  // The radius is measured from the returned centre in the caller's
  // coordinates, not taken from the solver, so that containment holds
  // whatever rounding did to the centre.
  double max_squared = 0;
  for (const Vec3& p : points) {
    max_squared = std::max(max_squared, SquaredNorm(p - center));
  }
  return Ball{center, std::sqrt(max_squared)};
}

}  // namespace radish
