#include "core/contour/marching_squares.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace divitor::contour {

namespace {

// Samples in a grid padded by one "outside" sample all around; padded index (I, J) is
// pixel (I-1, J-1).
template <class T>
class PaddedGrid {
 public:
  PaddedGrid(const T* v, int w, int h) : v_(v), w_(w), h_(h) {}
  int width() const { return w_ + 2; }
  int height() const { return h_ + 2; }
  bool inImage(int I, int J) const { return I >= 1 && J >= 1 && I <= w_ && J <= h_; }
  double at(int I, int J) const { return static_cast<double>(v_[static_cast<size_t>(J - 1) * static_cast<size_t>(w_) + static_cast<size_t>(I - 1)]); }
  bool material(int I, int J, double iso) const { return inImage(I, J) && at(I, J) > iso; }
  // Material flags of padded row J into row[0..width()), returns how many are set.
  int materialRow(int J, double iso, unsigned char* row) const {
    row[0] = row[w_ + 1] = 0;
    if (J < 1 || J > h_) {
      std::fill(row, row + w_ + 2, static_cast<unsigned char>(0));
      return 0;
    }
    const T* src = v_ + static_cast<size_t>(J - 1) * static_cast<size_t>(w_);
    int count = 0;
    if constexpr (std::is_integral_v<T>) {
      // v > iso for an integer v is v >= floor(iso) + 1: an integer compare the compiler
      // vectorises (this loop reads every pixel of every slice).
      const double first = std::floor(iso) + 1;
      if (first > std::numeric_limits<T>::max()) {
        std::fill(row, row + w_ + 2, static_cast<unsigned char>(0));
        return 0;
      }
      const T t = first < std::numeric_limits<T>::min() ? std::numeric_limits<T>::min() : static_cast<T>(first);
      for (int i = 0; i < w_; ++i) {
        const unsigned char m = src[i] >= t;
        row[i + 1] = m;
        count += m;
      }
    } else {
      for (int i = 0; i < w_; ++i) {
        const unsigned char m = static_cast<double>(src[i]) > iso;
        row[i + 1] = m;
        count += m;
      }
    }
    return count;
  }

 private:
  const T* v_;
  int w_, h_;
};

// Corners c0=(I,J) c1=(I+1,J) c2=(I+1,J+1) c3=(I,J+1), counter-clockwise in x/y; edge k
// joins corner k and corner k+1.
struct EdgeIds {
  int W, H;
  // Horizontal edges (I,J)-(I+1,J) first, then vertical edges (I,J)-(I,J+1).
  int horizontal(int I, int J) const { return J * W + I; }
  int vertical(int I, int J) const { return W * H + J * W + I; }
  int of(int I, int J, int k) const {
    switch (k) {
      case 0: return horizontal(I, J);
      case 1: return vertical(I + 1, J);
      case 2: return horizontal(I, J + 1);
      default: return vertical(I, J);
    }
  }
};

template <class T>
Vec2 edgePoint(const PaddedGrid<T>& g, const EdgeIds& ids, int id, double iso) {
  const bool vertical = id >= ids.W * ids.H;
  const int local = vertical ? id - ids.W * ids.H : id;
  const int I = local % ids.W, J = local / ids.W;
  const int I2 = vertical ? I : I + 1, J2 = vertical ? J + 1 : J;
  double t = 0.5;  // an edge to the outside pad: half a pixel beyond the last sample
  if (g.inImage(I, J) && g.inImage(I2, J2)) {
    const double a = g.at(I, J), b = g.at(I2, J2);
    t = (iso - a) / (b - a);
  } else if (!g.inImage(I, J)) {
    t = 0.5;
  }
  return {I - 1 + t * (I2 - I), J - 1 + t * (J2 - J)};
}

// Flags a[0..8] and b[0..8] all equal: the eight cells between them cross nothing.
bool uniformRun(const unsigned char* a, const unsigned char* b) {
  uint64_t wa, wb;
  std::memcpy(&wa, a, 8);
  std::memcpy(&wb, b, 8);
  constexpr uint64_t kAll = 0x0101010101010101ull;
  return wa == wb && (wa == 0 || wa == kAll) && a[8] == a[0] && b[8] == a[0];
}

template <class T>
std::vector<std::vector<Vec2>> trace(const PaddedGrid<T>& g, double iso) {
  const EdgeIds ids{g.width(), g.height()};
  // One buffer per thread, reset only where used: slices are contoured one after another.
  thread_local std::vector<int> next;
  thread_local std::vector<int> starts;
  const size_t edges = static_cast<size_t>(2 * ids.W * ids.H);
  if (next.size() < edges) next.assign(edges, -1);
  starts.clear();
  const int cornerI[4] = {0, 1, 1, 0}, cornerJ[4] = {0, 0, 1, 1};
  auto link = [&](int I, int J, int exitEdge, int entryEdge) {
    const int from = ids.of(I, J, exitEdge), to = ids.of(I, J, entryEdge);
    next[static_cast<size_t>(from)] = to;
    starts.push_back(from);
  };
  std::vector<unsigned char> rowA(static_cast<size_t>(ids.W)), rowB(static_cast<size_t>(ids.W));
  int countB = g.materialRow(0, iso, rowB.data());
  for (int J = 0; J + 1 < ids.H; ++J) {
    std::swap(rowA, rowB);
    const int countA = countB;
    countB = g.materialRow(J + 1, iso, rowB.data());
    if (countA == 0 && countB == 0) continue;  // nothing crosses between two empty rows
    for (int I = 0; I + 1 < ids.W; ++I) {
      // Eight cells at once where both rows hold nine equal flags (all air or all
      // material): most of a slice, and the per-cell test was most of the contouring.
      if (I + 9 <= ids.W && uniformRun(rowA.data() + I, rowB.data() + I)) {
        I += 7;
        continue;
      }
      const bool in[4] = {rowA[static_cast<size_t>(I)] != 0, rowA[static_cast<size_t>(I + 1)] != 0,
                          rowB[static_cast<size_t>(I + 1)] != 0, rowB[static_cast<size_t>(I)] != 0};
      const int count = in[0] + in[1] + in[2] + in[3];
      if (count == 0 || count == 4) continue;
      if (count == 2 && in[0] == in[2]) {
        // Saddle: the cell-centre average decides whether the two material corners connect.
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += g.at(I + cornerI[k], J + cornerJ[k]);
        const bool centreMaterial = sum / 4 > iso;
        for (int k = 0; k < 4; ++k) {
          if (centreMaterial && !in[k]) link(I, J, (k + 3) % 4, k);  // cut off the empty corner k
          if (!centreMaterial && in[k]) link(I, J, k, (k + 3) % 4);  // cut off the material corner k
        }
        continue;
      }
      int exitEdge = -1, entryEdge = -1;
      for (int k = 0; k < 4; ++k) {
        const bool a = in[k], b = in[(k + 1) % 4];
        if (a && !b) exitEdge = k;
        if (!a && b) entryEdge = k;
      }
      link(I, J, exitEdge, entryEdge);
    }
  }
  std::vector<std::vector<Vec2>> loops;
  for (const int s : starts) {
    if (next[static_cast<size_t>(s)] < 0) continue;  // already part of a traced loop
    std::vector<Vec2> loop;
    int e = s;
    while (e >= 0 && next[static_cast<size_t>(e)] >= 0) {
      loop.push_back(edgePoint(g, ids, e, iso));
      const int n = next[static_cast<size_t>(e)];
      next[static_cast<size_t>(e)] = -1;
      e = n;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  for (const int s : starts) next[static_cast<size_t>(s)] = -1;  // leave the buffer clean
  return loops;
}

}  // namespace

std::vector<std::vector<Vec2>> isoContours(const GreyImage& image, double iso) {
  return trace(PaddedGrid<float>(image.values, image.width, image.height), iso);
}

std::vector<std::vector<Vec2>> isoContours(const GreyImage16& image, double iso) {
  return trace(PaddedGrid<int16_t>(image.values, image.width, image.height), iso);
}

}  // namespace divitor::contour
