#include "core/contour/polygon_overlap.h"

#include <algorithm>
#include <cmath>

namespace divitor::contour {

namespace {

// The scan rows whose line y = (row + ½)·h crosses [lo, hi): half-open, so a vertex on a
// line counts once.
std::pair<int, int> rowsCrossing(double lo, double hi, double h) {
  return {static_cast<int>(std::ceil(lo / h - 0.5)), static_cast<int>(std::ceil(hi / h - 0.5)) - 1};
}

}  // namespace

// Bucketed by row (a counting pass, then a fill): a region's rows hold a handful of
// crossings each, where one sort of all of them was most of a division's time.
ScanLines::ScanLines(const Region& region, double h) : h_(h) {
  for (const auto* loop : region)
    for (const Vec2 p : *loop) bounds_.add(p);
  if (region.empty() || bounds_.lo.y > bounds_.hi.y) return;
  firstRow_ = rowsCrossing(bounds_.lo.y, bounds_.hi.y, h).first;
  const int rows = std::max(0, rowsCrossing(bounds_.lo.y, bounds_.hi.y, h).second - firstRow_ + 1);
  start_.assign(static_cast<size_t>(rows) + 1, 0);
  auto forEachCrossing = [&](auto visit) {
    for (const auto* loop : region) {
      const size_t n = loop->size();
      for (size_t i = 0; i < n; ++i) {
        const Vec2 a = (*loop)[i], b = (*loop)[(i + 1) % n];
        const auto [first, last] = rowsCrossing(std::min(a.y, b.y), std::max(a.y, b.y), h);
        for (int row = first; row <= last; ++row) visit(static_cast<size_t>(row - firstRow_), a, b, (row + 0.5) * h);
      }
    }
  };
  forEachCrossing([&](size_t r, Vec2, Vec2, double) { ++start_[r + 1]; });
  for (size_t r = 1; r < start_.size(); ++r) start_[r] += start_[r - 1];
  xs_.resize(start_.back());
  std::vector<size_t> fill(start_.begin(), start_.end() - 1);
  forEachCrossing([&](size_t r, Vec2 a, Vec2 b, double y) { xs_[fill[r]++] = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y); });
  for (size_t r = 0; r + 1 < start_.size(); ++r)
    std::sort(xs_.begin() + static_cast<std::ptrdiff_t>(start_[r]), xs_.begin() + static_cast<std::ptrdiff_t>(start_[r + 1]));
}

namespace {

// Length of the intersection of two even-odd interval lists on one line.
double sharedLength(const double* a, size_t na, const double* b, size_t nb) {
  double total = 0;
  size_t i = 0, j = 0;
  while (i + 1 < na && j + 1 < nb) {
    const double lo = std::max(a[i], b[j]), hi = std::min(a[i + 1], b[j + 1]);
    if (hi > lo) total += hi - lo;
    if (a[i + 1] < b[j + 1]) i += 2;
    else j += 2;
  }
  return total;
}

}  // namespace

double ScanLines::overlap(const ScanLines& other) const {
  if (start_.empty() || other.start_.empty() || !bounds_.overlaps(other.bounds_)) return 0;
  const int lastA = firstRow_ + static_cast<int>(start_.size()) - 2;
  const int lastB = other.firstRow_ + static_cast<int>(other.start_.size()) - 2;
  double length = 0;
  for (int row = std::max(firstRow_, other.firstRow_); row <= std::min(lastA, lastB); ++row) {
    const size_t ra = static_cast<size_t>(row - firstRow_), rb = static_cast<size_t>(row - other.firstRow_);
    length += sharedLength(xs_.data() + start_[ra], start_[ra + 1] - start_[ra], other.xs_.data() + other.start_[rb],
                           other.start_[rb + 1] - other.start_[rb]);
  }
  return length * h_;
}

double overlapArea(const Region& a, const Region& b, double h) {
  Box2 ba, bb;
  for (const auto* loop : a)
    for (const Vec2 p : *loop) ba.add(p);
  for (const auto* loop : b)
    for (const Vec2 p : *loop) bb.add(p);
  if (!ba.overlaps(bb)) return 0;
  return ScanLines(a, h).overlap(ScanLines(b, h));
}

double overlapArea(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double lineSpacing) {
  return overlapArea(Region{&a}, Region{&b}, lineSpacing);
}

}  // namespace divitor::contour
