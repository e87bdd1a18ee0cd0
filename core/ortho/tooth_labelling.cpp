#include "core/ortho/tooth_labelling.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <limits>
#include <map>

namespace divitor::ortho {

namespace {

constexpr int kFollowPasses = 2;  // times a slice is labelled again after cells followed their teeth

// A cell clipped to the image as half-open integer pixel bounds.
struct PixelBox {
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
  bool contains(int i, int j) const { return i >= i0 && i < i1 && j >= j0 && j < j1; }
  size_t pixels() const {
    return i1 > i0 && j1 > j0 ? static_cast<size_t>(i1 - i0) * static_cast<size_t>(j1 - j0) : 0;
  }
  double centreI() const { return 0.5 * (i0 + i1 - 1); }
  double centreJ() const { return 0.5 * (j0 + j1 - 1); }
};

PixelBox clipped(const CellRect& r, int columns, int rows) {
  auto lower = [](double v, int n) { return std::clamp(static_cast<int>(std::ceil(v)), 0, n); };
  return {lower(r.column, columns), lower(r.column + r.width, columns), lower(r.row, rows),
          lower(r.row + r.height, rows)};
}

struct Track {
  int fdi = 0;
  // Re-anchoring: how far each edge of the predicted cell has moved (pixels; left, right,
  // top, bottom as i0, i1, j0, j1).
  int left = 0, right = 0, top = 0, bottom = 0;
  int maxGrowth = 0;  // pixels a cell may grow by, each way (beyond that it moves)
  bool active = true, seen = false, reanchored = false;
  int faceSlice = -1;
  int steady = 0;            // consecutive slices whose area held still
  bool settled = false;      // below its widest level: its area held still on 2 slices running, or fell from its peak
  size_t peak = 0;           // its largest area so far
  int growthLimit = 1;       // pixels it may grow beyond its pixels of the slice above
  std::vector<size_t> area;  // per processed slice
  PixelBox box;              // this slice's cell
};

class SliceLabeller {
 public:
  SliceLabeller(const Volume& volume, int plasterHu, std::vector<Track>& tracks)
      : volume_(volume), plasterHu_(plasterHu), tracks_(tracks), columns_(volume.size[0]), rows_(volume.size[1]),
        cur_(volume.sliceVoxels(), 0), prev_(volume.sliceVoxels(), 0), main_(volume.sliceVoxels(), 0),
        prevMain_(volume.sliceVoxels(), 0), dist_(volume.sliceVoxels(), 0),
        metal_(volume.sliceVoxels(), 0), stamp_(volume.sliceVoxels(), 0) {}

  void setMetal(int metalHu) { metalHu_ = metalHu; }

  // Labels slice k into cur(); the tracks' boxes must be set for k.
  void label(int k) {
    hu_ = volume_.slice(k);
    std::fill(cur_.begin(), cur_.end(), uint8_t{0});
    markMetal();
    queue_ = {};
    pushed_ = 0;
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (!tracks_[t].active) continue;
      const uint8_t l = static_cast<uint8_t>(t + 1);
      forEach(tracks_[t].box, [&](int, int, size_t p) {
        if (prev_[p] == l && cur_[p] == 0 && plaster(p)) cur_[p] = l, dist_[p] = 0;
      });
    }
    pushFrontier();
    race();
    seedNewPlaster();
    race();
    returnDetachedPieces();
  }

  void endSlice() {
    std::swap(prev_, cur_);
    std::swap(prevMain_, main_);
  }
  // Pixel (i, j) lies in the cell of an active tooth other than `self`.
  bool inOtherCell(int i, int j, const Track& self) const {
    for (const Track& t : tracks_)
      if (&t != &self && t.active && t.box.contains(i, j)) return true;
    return false;
  }
  const std::vector<uint8_t>& current() const { return cur_; }
  std::vector<uint8_t>& current() { return cur_; }
  bool plaster(size_t p) const { return hu_[p] >= plasterHu_ && !metal_[p]; }
  size_t index(int i, int j) const { return static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(i); }

  template <typename F>
  void forEach(const PixelBox& b, F&& f) const {
    for (int j = b.j0; j < b.j1; ++j)
      for (int i = b.i0; i < b.i1; ++i) f(i, j, index(i, j));
  }

 private:
  struct Pixel {
    int i, j;
  };

  void claim(int i, int j, size_t p, uint8_t l, uint16_t d) {
    cur_[p] = l;
    dist_[p] = d;
    queue_.push({hu_[p], ++pushed_, i, j});
  }

  // The claimed pixels next to unclaimed plaster of their own cell start the race.
  void pushFrontier() {
    static constexpr int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (!tracks_[t].active) continue;
      const uint8_t l = static_cast<uint8_t>(t + 1);
      const PixelBox& box = tracks_[t].box;
      forEach(box, [&](int i, int j, size_t p) {
        if (cur_[p] != l) return;
        for (int n = 0; n < 4; ++n) {
          const int ni = i + di[n], nj = j + dj[n];
          if (!box.contains(ni, nj)) continue;
          const size_t q = index(ni, nj);
          if (cur_[q] == 0 && plaster(q)) {
            queue_.push({hu_[p], ++pushed_, i, j});
            return;
          }
        }
      });
    }
  }

  // A needle and its partial-volume rim are never tooth.
  void markMetal() {
    std::fill(metal_.begin(), metal_.end(), uint8_t{0});
    for (int j = 0; j < rows_; ++j)
      for (int i = 0; i < columns_; ++i) {
        if (hu_[index(i, j)] < metalHu_) continue;
        for (int dj = -2; dj <= 2; ++dj)
          for (int di = -2; di <= 2; ++di)
            if (i + di >= 0 && j + dj >= 0 && i + di < columns_ && j + dj < rows_) metal_[index(i + di, j + dj)] = 1;
      }
  }

  bool inActiveCell(int i, int j) const {
    for (const Track& t : tracks_)
      if (t.active && t.box.contains(i, j)) return true;
    return false;
  }

  // A race from every claimed pixel: each tooth takes the unclaimed plaster of its own cell
  // it reaches first, at most growthLimit pixels from where it stood on the slice above (a
  // crown widens slowly downwards; the base face's plaster arrives all at once).
  void race() {
    static constexpr int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    while (!queue_.empty()) {
      const Pixel px{queue_.top().i, queue_.top().j};
      queue_.pop();
      const size_t p = index(px.i, px.j);
      const uint8_t l = cur_[p];
      if (dist_[p] >= tracks_[static_cast<size_t>(l - 1)].growthLimit) continue;
      const uint16_t d = static_cast<uint16_t>(dist_[p] + 1);
      const PixelBox& box = tracks_[static_cast<size_t>(l - 1)].box;
      for (int n = 0; n < 4; ++n) {
        const int i = px.i + di[n], j = px.j + dj[n];
        if (!box.contains(i, j)) continue;
        const size_t q = index(i, j);
        if (cur_[q] == 0 && plaster(q)) claim(i, j, q, l, d);
      }
    }
  }

  // Plaster in the cells that no tooth reached: a cusp or tip appearing. Each connected
  // piece goes to the cell whose centre is nearest its centroid (among cells holding it),
  // unless it touches a tooth inside that tooth's cell (plaster beyond the tooth's growth:
  // the base) or runs out of the cells (plaster entering from outside: the base, or an
  // unnumbered tooth). Touching a tooth beyond its cell says nothing: the tooth could not
  // claim it there (a neighbour's crown beside it, whose tip it took on a slice above).
  void seedNewPlaster() {
    ++stampValue_;
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (!tracks_[t].active) continue;
      forEach(tracks_[t].box, [&](int i, int j, size_t p) {
        if (cur_[p] == 0 && stamp_[p] != stampValue_ && plaster(p)) seedPiece(i, j, t);
      });
    }
  }

  // Below a contact two crowns part: a piece of a tooth's pixels cut off from its largest
  // piece on this slice, that was part of its largest piece on the slice above and touches
  // another tooth, is that tooth's flank, kept from where the contact joined them; it goes
  // to the tooth it touches most (when that tooth's cell holds it). A piece that stood apart
  // already (a molar's cusp) stays, touching a neighbour or not.
  void returnDetachedPieces() {
    std::fill(main_.begin(), main_.end(), uint8_t{0});
    static constexpr int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (size_t t = 0; t < tracks_.size(); ++t) {
      if (!tracks_[t].active) continue;
      const uint8_t l = static_cast<uint8_t>(t + 1);
      ++stampValue_;
      pieces_.clear();
      forEach(tracks_[t].box, [&](int i, int j, size_t p) {
        if (cur_[p] != l || stamp_[p] == stampValue_) return;
        Piece piece;
        piece.begin = piece_.size();
        piece_.push_back({i, j});
        stamp_[p] = stampValue_;
        for (size_t n = piece.begin; n < piece_.size(); ++n) {
          const Pixel px = piece_[n];
          for (int d = 0; d < 4; ++d) {
            const int ni = px.i + di[d], nj = px.j + dj[d];
            if (ni < 0 || nj < 0 || ni >= columns_ || nj >= rows_) continue;
            const size_t q = index(ni, nj);
            if (cur_[q] == l) {
              if (stamp_[q] != stampValue_) stamp_[q] = stampValue_, piece_.push_back({ni, nj});
            } else if (cur_[q] != 0) {
              ++piece.touches[cur_[q]];
            }
          }
          piece.wasMain = piece.wasMain || prevMain_[index(px.i, px.j)] == l;
        }
        piece.end = piece_.size();
        pieces_.push_back(std::move(piece));
      });
      if (pieces_.empty()) continue;
      size_t largest = 0;
      for (size_t n = 1; n < pieces_.size(); ++n)
        if (pieces_[n].size() > pieces_[largest].size()) largest = n;
      for (size_t m = pieces_[largest].begin; m < pieces_[largest].end; ++m) main_[index(piece_[m].i, piece_[m].j)] = l;
      for (size_t n = 0; n < pieces_.size(); ++n) {
        const Piece& piece = pieces_[n];
        if (n == largest || piece.touches.empty() || !piece.wasMain) continue;
        uint8_t to = 0;
        size_t most = 0;
        for (const auto& [other, count] : piece.touches)
          if (count > most) most = count, to = other;
        const PixelBox& box = tracks_[static_cast<size_t>(to - 1)].box;
        bool inside = true;
        for (size_t m = piece.begin; m < piece.end && inside; ++m) inside = box.contains(piece_[m].i, piece_[m].j);
        if (!inside) continue;
        for (size_t m = piece.begin; m < piece.end; ++m) cur_[index(piece_[m].i, piece_[m].j)] = to;
      }
      piece_.clear();
    }
  }

  void seedPiece(int i0, int j0, size_t startTrack) {
    static constexpr int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    piece_.clear();
    piece_.push_back({i0, j0});
    stamp_[index(i0, j0)] = stampValue_;
    double si = 0, sj = 0;
    bool attached = false;
    for (size_t n = 0; n < piece_.size(); ++n) {
      const Pixel px = piece_[n];
      si += px.i, sj += px.j;
      for (int d = 0; d < 4; ++d) {
        const int i = px.i + di[d], j = px.j + dj[d];
        if (i < 0 || j < 0 || i >= columns_ || j >= rows_) continue;
        const size_t q = index(i, j);
        if (stamp_[q] == stampValue_ || !plaster(q)) continue;
        if (cur_[q] != 0) {
          attached = attached || tracks_[static_cast<size_t>(cur_[q] - 1)].box.contains(px.i, px.j);
          continue;
        }
        if (!inActiveCell(i, j)) {
          attached = true;
          continue;
        }
        stamp_[q] = stampValue_;
        piece_.push_back({i, j});
      }
    }
    if (attached) return;
    const double ci = si / static_cast<double>(piece_.size()), cj = sj / static_cast<double>(piece_.size());
    const int ri = static_cast<int>(std::lround(ci)), rj = static_cast<int>(std::lround(cj));
    size_t chosen = startTrack;
    double best = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < tracks_.size(); ++t) {
      const Track& tr = tracks_[t];
      if (!tr.active || !tr.box.contains(ri, rj)) continue;
      const double d = std::hypot(tr.box.centreI() - ci, tr.box.centreJ() - cj);
      if (d < best) best = d, chosen = t;
    }
    const uint8_t l = static_cast<uint8_t>(chosen + 1);
    for (const Pixel& px : piece_)
      if (tracks_[chosen].box.contains(px.i, px.j)) claim(px.i, px.j, index(px.i, px.j), l, 0);
  }

  const Volume& volume_;
  int plasterHu_;
  std::vector<Track>& tracks_;
  int columns_, rows_;
  const int16_t* hu_ = nullptr;
  int metalHu_ = 2500;
  std::vector<uint8_t> cur_, prev_;
  std::vector<uint8_t> main_, prevMain_;  // each tooth's largest piece (its label) on this slice, the slice above
  std::vector<uint16_t> dist_;
  std::vector<uint8_t> metal_;
  std::vector<uint32_t> stamp_;
  uint32_t stampValue_ = 0;
  // Flooding order of the race: brightest first, then first come (a watershed from the
  // teeth's pixels): between two crowns the split falls on the darkest line, the neck where
  // partial volume lowers the HU, instead of wherever two breadth-first fronts meet.
  struct Entry {
    int16_t hu;
    uint32_t order;
    int i, j;
    bool operator<(const Entry& o) const { return hu != o.hu ? hu < o.hu : order > o.order; }
  };
  std::priority_queue<Entry> queue_;
  uint32_t pushed_ = 0;
  std::vector<Pixel> piece_;
  struct Piece {
    size_t begin = 0, end = 0;         // its pixels in piece_
    std::map<uint8_t, size_t> touches;  // other teeth's pixels beside it
    bool wasMain = false;               // a pixel of it was in the tooth's largest piece on the slice above
    size_t size() const { return end - begin; }
  };
  std::vector<Piece> pieces_;
};

struct SliceStats {
  size_t area = 0;
  // How far the tooth's plaster runs on over each edge of its cell into unclaimed plaster
  // (pixels, at most its growth limit): where it leaves its cell.
  int overLeft = 0, overRight = 0, overTop = 0, overBottom = 0;
  size_t outline = 0;  // its pixels next to a pixel of no tooth or another
  size_t onBase = 0;   // ... of which next to unclaimed plaster inside its cell
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;  // bounds of its pixels (half-open)
  bool leaves() const { return overLeft + overRight + overTop + overBottom > 0; }
};

SliceStats toothStats(const SliceLabeller& s, const Track& t, uint8_t l, int columns, int rows) {
  SliceStats st;
  const auto& cur = s.current();
  const PixelBox& b = t.box;
  st.i0 = b.i1, st.i1 = b.i0, st.j0 = b.j1, st.j1 = b.j0;
  auto run = [&](int i, int j, int di, int dj) {
    int n = 0;
    for (i += di, j += dj; n < t.growthLimit && i >= 0 && j >= 0 && i < columns && j < rows; i += di, j += dj, ++n) {
      const size_t q = s.index(i, j);
      // Plaster in a neighbour's cell is the neighbour's to claim: the cell does not follow into it.
      if (cur[q] != 0 || !s.plaster(q) || s.inOtherCell(i, j, t)) break;
    }
    return n;
  };
  s.forEach(b, [&](int i, int j, size_t p) {
    if (cur[p] != l) return;
    ++st.area;
    st.i0 = std::min(st.i0, i), st.i1 = std::max(st.i1, i + 1), st.j0 = std::min(st.j0, j), st.j1 = std::max(st.j1, j + 1);
    bool edge = false, base = false;
    auto look = [&](int ni, int nj) {
      if (ni < 0 || nj < 0 || ni >= columns || nj >= rows) return;
      const size_t q = s.index(ni, nj);
      if (cur[q] == l) return;
      edge = true;
      if (cur[q] == 0 && b.contains(ni, nj) && s.plaster(q)) base = true;
    };
    look(i - 1, j), look(i + 1, j), look(i, j - 1), look(i, j + 1);
    st.outline += edge ? 1 : 0;
    st.onBase += base ? 1 : 0;
    if (i == b.i0) st.overLeft = std::max(st.overLeft, run(i, j, -1, 0));
    if (i == b.i1 - 1) st.overRight = std::max(st.overRight, run(i, j, 1, 0));
    if (j == b.j0) st.overTop = std::max(st.overTop, run(i, j, 0, -1));
    if (j == b.j1 - 1) st.overBottom = std::max(st.overBottom, run(i, j, 0, 1));
  });
  return st;
}

// The cell follows the tooth's plaster out over an edge: that edge moves out by the
// overflow; the opposite edge follows by as much, but never into the tooth's pixels. A
// leaning crown (free pixels behind it) moves its cell along; a crown widening beyond
// its cell on one side (a lingual foot at the gum) keeps its other side and the cell grows,
// by at most the growth limit each way (a crown's flank runs out that far beyond a section
// drawn at mid height; more is another crown's plaster the grid does not hold, which the
// tooth would take whole).
void followOverflow(Track& t, const SliceStats& st) {
  const int gapLeft = st.i0 - t.box.i0, gapRight = t.box.i1 - st.i1, gapTop = st.j0 - t.box.j0, gapBottom = t.box.j1 - st.j1;
  t.right += st.overRight, t.left += std::min(st.overRight, std::max(0, gapLeft));
  t.left -= st.overLeft, t.right -= std::min(st.overLeft, std::max(0, gapRight));
  t.bottom += st.overBottom, t.top += std::min(st.overBottom, std::max(0, gapTop));
  t.top -= st.overTop, t.bottom -= std::min(st.overTop, std::max(0, gapBottom));
  const auto limit = [&](int& lo, int& hi, bool outHigh) {
    const int excess = (hi - lo) - t.maxGrowth;
    if (excess <= 0) return;
    if (outHigh) hi -= excess;
    else lo += excess;
  };
  limit(t.left, t.right, st.overRight > 0);
  limit(t.top, t.bottom, st.overBottom > 0);
  t.reanchored = true;
}

PixelBox trackBox(const CellRect& cell, const Track& t, int columns, int rows) {
  return clipped({cell.column + t.left, cell.row + t.top, cell.width + t.right - t.left, cell.height + t.bottom - t.top},
                 columns, rows);
}

struct CellFill {
  double plaster = 0, unclaimed = 0;  // shares of the cell's pixels
};

CellFill cellFill(const SliceLabeller& s, const PixelBox& b) {
  size_t plaster = 0, unclaimed = 0;
  const auto& cur = s.current();
  s.forEach(b, [&](int, int, size_t p) {
    if (!s.plaster(p)) return;
    ++plaster;
    unclaimed += cur[p] == 0 ? 1 : 0;
  });
  const double n = static_cast<double>(std::max<size_t>(1, b.pixels()));
  return {static_cast<double>(plaster) / n, static_cast<double>(unclaimed) / n};
}

// Each tooth keeps only its largest 6-connected piece: crumbs claimed on a slice or two
// (a neighbour's flank, a sliver of the base) would be separate shells of its mesh.
void keepLargestPieces(ToothLabels& out) {
  const size_t columns = static_cast<size_t>(out.columns), rows = static_cast<size_t>(out.rows);
  const size_t slices = static_cast<size_t>(out.lastSlice - out.firstSlice + 1);
  std::vector<uint32_t> piece(out.labels.size(), 0);
  std::vector<size_t> stack;
  std::map<uint8_t, std::pair<uint32_t, size_t>> largest;  // label -> (piece, voxels)
  uint32_t pieces = 0;
  for (size_t v = 0; v < out.labels.size(); ++v) {
    const uint8_t l = out.labels[v];
    if (l == 0 || piece[v] != 0) continue;
    const uint32_t id = ++pieces;
    size_t count = 0;
    stack.assign(1, v);
    piece[v] = id;
    while (!stack.empty()) {
      const size_t p = stack.back();
      stack.pop_back();
      ++count;
      const size_t i = p % columns, j = (p / columns) % rows, k = p / (columns * rows);
      auto visit = [&](size_t q) {
        if (out.labels[q] == l && piece[q] == 0) piece[q] = id, stack.push_back(q);
      };
      if (i > 0) visit(p - 1);
      if (i + 1 < columns) visit(p + 1);
      if (j > 0) visit(p - columns);
      if (j + 1 < rows) visit(p + columns);
      if (k > 0) visit(p - columns * rows);
      if (k + 1 < slices) visit(p + columns * rows);
    }
    auto& best = largest[l];
    if (count > best.second) best = {id, count};
  }
  for (size_t v = 0; v < out.labels.size(); ++v)
    if (out.labels[v] != 0 && piece[v] != largest[out.labels[v]].first) out.labels[v] = 0;
}

}  // namespace

ToothLabels labelTeeth(const Volume& volume, int plasterHu, const CastLevels& levels,
                       const std::map<int, std::vector<CellRect>>& grid, const std::set<int>& keySlices,
                       const LabellingOptions& options) {
  ToothLabels out;
  out.columns = volume.size[0], out.rows = volume.size[1];
  out.firstSlice = std::min(levels.baseBack, levels.crownEnd);
  out.lastSlice = std::max(levels.baseBack, levels.crownEnd);
  const size_t sliceVoxels = volume.sliceVoxels();
  out.labels.assign(static_cast<size_t>(out.lastSlice - out.firstSlice + 1) * sliceVoxels, 0);

  std::vector<Track> tracks;
  std::vector<const std::vector<CellRect>*> cells;
  const double pixel = std::min(volume.spacing.x, volume.spacing.y);
  const double growthMm = std::max(options.growthLimitMm, options.growthPerMm * volume.spacing.z);
  const int growthLimit = std::clamp(static_cast<int>(std::lround(growthMm / pixel)), 1, 60000);
  for (const auto& [fdi, c] : grid) {
    tracks.push_back({});
    tracks.back().fdi = fdi;
    tracks.back().maxGrowth = static_cast<int>(std::lround(options.growthLimitMm / pixel));
    cells.push_back(&c);
  }
  SliceLabeller labeller(volume, plasterHu, tracks);
  labeller.setMetal(static_cast<int>(std::lround(options.metalHu)));
  std::vector<int> order;  // slices in processing order: tips first, on into the base while a face is unfound
  for (int k = levels.crownEnd;; k -= levels.crownStep) {
    order.push_back(k);
    if (k == levels.baseBack) break;
  }
  const size_t inBase = static_cast<size_t>(std::abs(levels.crownEnd - levels.baseEdge));
  auto stored = [&](int k) { return out.labels.data() + static_cast<size_t>(k - out.firstSlice) * sliceVoxels; };

  for (size_t step = 0; step < order.size(); ++step) {
    const int k = order[step];
    const bool key = keySlices.count(k) > 0;
    for (size_t t = 0; t < tracks.size(); ++t) {
      Track& tr = tracks[t];
      if (key) tr.left = tr.right = tr.top = tr.bottom = 0;
      tr.box = trackBox((*cells[t])[static_cast<size_t>(k)], tr, out.columns, out.rows);
      // Below its widest level a crown no longer widens: a pixel a slice (a sloping face's
      // first plaster beside it is not crown).
      tr.growthLimit = tr.settled ? 1 : growthLimit;
      tr.area.push_back(0);
    }
    labeller.label(k);
    // A crown whose plaster runs on over its cell's edge is followed on this slice already
    // (its cell moved or grown, the slice labelled again), not a slice late: a crown
    // widening towards the gum outside its cell keeps its foot.
    for (int pass = 0; pass < kFollowPasses; ++pass) {
      bool moved = false;
      for (size_t t = 0; t < tracks.size(); ++t) {
        Track& tr = tracks[t];
        if (!tr.active || !tr.seen) continue;
        const SliceStats st = toothStats(labeller, tr, static_cast<uint8_t>(t + 1), out.columns, out.rows);
        if (!st.leaves()) continue;
        followOverflow(tr, st);
        tr.box = trackBox((*cells[t])[static_cast<size_t>(k)], tr, out.columns, out.rows);
        moved = true;
      }
      if (!moved) break;
      labeller.label(k);
    }
    auto& cur = labeller.current();
    bool anyGrowing = false;
    for (const Track& tr : tracks) anyGrowing = anyGrowing || (tr.active && tr.seen);
    if (step > inBase && !anyGrowing) break;
    const bool lastSlice = step + 1 == order.size();
    for (size_t t = 0; t < tracks.size(); ++t) {
      Track& tr = tracks[t];
      if (!tr.active) continue;
      const uint8_t l = static_cast<uint8_t>(t + 1);
      const CellFill fill = cellFill(labeller, tr.box);
      const SliceStats st = toothStats(labeller, tr, l, out.columns, out.rows);
      const size_t before = tr.area.size() >= 2 ? tr.area[tr.area.size() - 2] : 0;
      // Below a crown's widest level its area holds still; the base arriving makes it jump.
      const bool jumped = tr.settled && static_cast<double>(st.area) > options.faceJump * static_cast<double>(before);
      // Below its widest level a crown stands in air (or against its neighbours): plaster
      // along its outline that it may not claim is the base arriving beside it.
      const bool onBase = tr.settled && static_cast<double>(st.onBase) >= options.faceContact * static_cast<double>(st.outline);
      const bool face = tr.seen && (lastSlice || jumped || onBase || fill.plaster >= options.faceFill ||
                                    fill.unclaimed >= options.faceUnclaimed);
      if (face) {
        labeller.forEach(tr.box, [&](int, int, size_t p) { cur[p] = cur[p] == l ? 0 : cur[p]; });
        tr.active = false;
        tr.faceSlice = k;
        // Slices just above the face whose area jumped hold the sloping face, not the crown.
        for (int back = 0; back < options.maxFaceSlope && step >= static_cast<size_t>(back) + 2; ++back) {
          const size_t s = step - 1 - static_cast<size_t>(back);
          if (!(static_cast<double>(tr.area[s]) > options.faceJump * static_cast<double>(tr.area[s - 1]))) break;
          uint8_t* old = stored(order[s]);
          for (size_t p = 0; p < sliceVoxels; ++p) old[p] = old[p] == l ? 0 : old[p];
          tr.area[s] = 0;
        }
        continue;
      }
      tr.area.back() = st.area;
      if (st.area == 0) continue;
      tr.seen = true;
      const double change = std::abs(static_cast<double>(st.area) - static_cast<double>(before));
      tr.steady = before > 0 && change <= options.steadyChange * static_cast<double>(before) ? tr.steady + 1 : 0;
      // A real crown narrows towards its cervix below its widest level (the phantom's
      // columns hold still): either says the widest level is passed.
      tr.peak = std::max(tr.peak, st.area);
      const bool fell = static_cast<double>(st.area) < (1 - options.steadyChange) * static_cast<double>(tr.peak);
      tr.settled = tr.settled || tr.steady >= 2 || fell;
      if (st.leaves()) followOverflow(tr, st);  // still beyond its cell: followed on the next slice
    }
    std::copy(cur.begin(), cur.end(), stored(k));
    labeller.endSlice();
  }

  keepLargestPieces(out);
  for (const Track& tr : tracks) {
    ToothRegion r;
    r.fdi = tr.fdi;
    r.faceSlice = tr.faceSlice;
    r.reanchored = tr.reanchored;
    r.i0 = out.columns, r.j0 = out.rows;
    out.teeth.push_back(r);
  }
  for (int k = out.firstSlice; k <= out.lastSlice; ++k) {
    const uint8_t* s = stored(k);
    for (int j = 0; j < out.rows; ++j)
      for (int i = 0; i < out.columns; ++i) {
        const uint8_t l = s[static_cast<size_t>(j) * static_cast<size_t>(out.columns) + static_cast<size_t>(i)];
        if (l == 0) continue;
        ToothRegion& r = out.teeth[static_cast<size_t>(l - 1)];
        if (r.voxels++ == 0) r.firstSlice = k;
        r.lastSlice = k;
        r.i0 = std::min(r.i0, i), r.i1 = std::max(r.i1, i + 1);
        r.j0 = std::min(r.j0, j), r.j1 = std::max(r.j1, j + 1);
      }
  }
  return out;
}

}  // namespace divitor::ortho
