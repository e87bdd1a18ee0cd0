#include "core/contour/loop_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace divitor::contour {

// Distances are segmentDistance's, as distanceToLoops computes them, so that both give the
// same bits.
LoopIndex::LoopIndex(const std::vector<std::vector<Vec2>>& loops) {
  for (const auto& loop : loops)
    for (size_t i = 0; i < loop.size(); ++i) {
      edges_.push_back({loop[i], loop[(i + 1) % loop.size()]});
      box_.add(loop[i]);
    }
  if (edges_.empty()) return;
  // About four edges per cell.
  const double w = box_.hi.x - box_.lo.x, h = box_.hi.y - box_.lo.y;
  cell_ = std::max(std::sqrt(std::max(w * h, 1e-12) * 4 / static_cast<double>(edges_.size())), 1e-9);
  columns_ = std::min(4096, static_cast<int>(w / cell_) + 1);
  rows_ = std::min(4096, static_cast<int>(h / cell_) + 1);
  cell_ = std::max({cell_, w / columns_, h / rows_}) * (1 + 1e-12);
  std::vector<uint32_t> count(static_cast<size_t>(columns_) * static_cast<size_t>(rows_) + 1, 0);
  auto eachCell = [&](const Edge& e, auto visit) {
    const int i0 = column(std::min(e.a.x, e.b.x)), i1 = column(std::max(e.a.x, e.b.x));
    const int j0 = row(std::min(e.a.y, e.b.y)), j1 = row(std::max(e.a.y, e.b.y));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) visit(static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(i));
  };
  for (const Edge& e : edges_) eachCell(e, [&](size_t c) { ++count[c + 1]; });
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  start_ = count;
  items_.resize(count.back());
  for (uint32_t k = 0; k < edges_.size(); ++k) eachCell(edges_[k], [&](size_t c) { items_[count[c]++] = k; });
}

int LoopIndex::column(double x) const { return std::clamp(static_cast<int>(std::floor((x - box_.lo.x) / cell_)), 0, columns_ - 1); }
int LoopIndex::row(double y) const { return std::clamp(static_cast<int>(std::floor((y - box_.lo.y) / cell_)), 0, rows_ - 1); }

template <typename Visit>
void LoopIndex::forCell(int i, int j, Visit visit) const {
  const size_t c = static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(i);
  for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) visit(edges_[items_[k]]);
}

double LoopIndex::distance(Vec2 p) const {
  double best = std::numeric_limits<double>::infinity();
  if (edges_.empty()) return best;
  const bool within = p.x >= box_.lo.x && p.x <= box_.hi.x && p.y >= box_.lo.y && p.y <= box_.hi.y;
  if (!within) {  // rings around a clamped cell give no bound: every edge
    for (const Edge& e : edges_) best = std::min(best, segmentDistance(p, e.a, e.b));
    return best;
  }
  const int ci = column(p.x), cj = row(p.y);
  const int rings = std::max(columns_, rows_);
  for (int r = 0; r <= rings; ++r) {
    // Cells at Chebyshev distance r from p's cell.
    for (int j = cj - r; j <= cj + r; ++j) {
      if (j < 0 || j >= rows_) continue;
      const bool edgeRow = j == cj - r || j == cj + r;
      for (int i = ci - r; i <= ci + r; i += (edgeRow || r == 0) ? 1 : 2 * r) {
        if (i < 0 || i >= columns_) continue;
        forCell(i, j, [&](const Edge& e) { best = std::min(best, segmentDistance(p, e.a, e.b)); });
      }
    }
    // Every edge not seen lies in a cell r + 1 or more away: at least r cells from p.
    if (best <= r * cell_) break;
  }
  return best;
}

bool LoopIndex::inside(Vec2 p) const {
  if (edges_.empty() || p.y < box_.lo.y || p.y > box_.hi.y) return false;
  const int j = row(p.y);
  bool in = false;
  for (int i = p.x < box_.lo.x ? 0 : column(p.x); i < columns_; ++i)
    forCell(i, j, [&](const Edge& e) {
      // insideLoop's test and arithmetic, with its edge order (loop[i], loop[i - 1]).
      const Vec2 a = e.b, b = e.a;
      if ((a.y > p.y) != (b.y > p.y)) {
        const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
        // Counted once: in the cell holding the crossing (x kept on the edge for that).
        if (p.x < x && column(std::clamp(x, std::min(a.x, b.x), std::max(a.x, b.x))) == i) in = !in;
      }
    });
  return in;
}

}  // namespace divitor::contour
