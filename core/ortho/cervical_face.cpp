#include "core/ortho/cervical_face.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/geometry/least_squares.h"

namespace divitor::ortho {

namespace {

constexpr int kRingInner = 2, kRingOuter = 4;  // pixels beyond the tooth's bounds
constexpr double kOutlier = 0.5;               // slices off the first plane: another surface, refit without it
constexpr size_t kMinColumns = 6;

// The unlabelled pixels (on labelK) of the ring around the tooth's bounds.
template <typename Visit>
void forRing(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int labelK, Visit visit) {
  const int i0 = std::max(0, r.i0 - kRingOuter), i1 = std::min(volume.size[0], r.i1 + kRingOuter);
  const int j0 = std::max(0, r.j0 - kRingOuter), j1 = std::min(volume.size[1], r.j1 + kRingOuter);
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      if (i >= r.i0 - kRingInner && i < r.i1 + kRingInner && j >= r.j0 - kRingInner && j < r.j1 + kRingInner) continue;
      if (labels.at(i, j, labelK) == 0) visit(i, j);
    }
}

// The median grey value of slice k over the ring; nothing there: the lowest HU.
double ringMedian(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int k) {
  std::vector<double> values;
  forRing(volume, labels, r, k, [&](int i, int j) { values.push_back(volume.at(i, j, k)); });
  if (values.empty()) return -1024;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

struct Column {
  double x, y, height;  // pixel offsets from the tooth's centre; face height in slices
};

// Least squares height = a + b·x + c·y over the columns; nullopt when they do not span a plane.
std::optional<std::array<double, 3>> fitHeights(const std::vector<Column>& columns) {
  LeastSquares<3> fit;
  for (const Column& c : columns) fit.add({1, c.x, c.y}, c.height);
  return fit.solve();
}

}  // namespace

double CervicalFace::baseShare(int k) const { return std::clamp(crownStep * (gumSlice - k) + 0.5, 0.0, 1.0); }

double CervicalFace::baseShare(int i, int j, int k) const {
  return std::clamp(crownStep * (gumSliceAt(i, j) - k) + 0.5, 0.0, 1.0);
}

CervicalFace cervicalFace(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int crownStep,
                          double iso) {
  CervicalFace f;
  f.crownStep = crownStep > 0 ? 1 : -1;
  const int tip = f.crownStep > 0 ? r.lastSlice : r.firstSlice, lastCrown = f.crownStep > 0 ? r.firstSlice : r.lastSlice;
  f.air = std::min(ringMedian(volume, labels, r, tip), iso - 1);
  f.plaster = 2 * iso - f.air;
  // Per ring column, the base's shares of the three slices from below the face slice to
  // the last crown slice, counted from the base's side: the face's height there (box
  // model); a column saturated at either end lies outside that band.
  const int band[3] = {lastCrown - 2 * f.crownStep, lastCrown - f.crownStep, lastCrown};
  const double xc = (r.i0 + r.i1 - 1) / 2.0, yc = (r.j0 + r.j1 - 1) / 2.0;
  f.centreI = xc, f.centreJ = yc;
  std::vector<Column> columns;
  forRing(volume, labels, r, lastCrown, [&](int i, int j) {
    double shares = 0;
    for (const int k : band)
      shares += k >= 0 && k < volume.size[2] ? std::clamp((volume.at(i, j, k) - f.air) / (f.plaster - f.air), 0.0, 1.0) : 0.0;
    if (shares > 0.05 && shares < 2.95) columns.push_back({i - xc, j - yc, band[0] - 0.5 * f.crownStep + f.crownStep * shares});
  });
  auto fit = columns.size() >= kMinColumns ? fitHeights(columns) : std::nullopt;
  if (fit) {  // once more without the columns far off the plane (a bubble, another surface)
    std::vector<Column> kept;
    for (const Column& c : columns)
      if (std::fabs((*fit)[0] + (*fit)[1] * c.x + (*fit)[2] * c.y - c.height) < kOutlier) kept.push_back(c);
    if (kept.size() >= kMinColumns) fit = fitHeights(kept);
  }
  if (fit) {
    f.gumSlice = (*fit)[0];
    f.slopeI = (*fit)[1], f.slopeJ = (*fit)[2];
  } else if (!columns.empty()) {  // a ring on one side only: the median height
    std::vector<double> h;
    for (const Column& c : columns) h.push_back(c.height);
    std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(h.size() / 2), h.end());
    f.gumSlice = h[h.size() / 2];
  } else {  // no face beside the tooth: at the boundary of its last crown slice
    f.gumSlice = lastCrown - 0.5 * f.crownStep;
  }
  return f;
}

}  // namespace divitor::ortho
