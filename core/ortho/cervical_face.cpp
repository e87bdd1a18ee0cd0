#include "core/ortho/cervical_face.h"

#include <algorithm>
#include <vector>

namespace divitor::ortho {

namespace {

constexpr int kRingInner = 2, kRingOuter = 4;  // pixels beyond the tooth's bounds

// The median grey value of slice k over the pixels unlabelled on labelK in the ring
// around the tooth's bounds; nothing there: the lowest HU.
double ringMedian(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int k, int labelK) {
  std::vector<double> values;
  const int i0 = std::max(0, r.i0 - kRingOuter), i1 = std::min(volume.size[0], r.i1 + kRingOuter);
  const int j0 = std::max(0, r.j0 - kRingOuter), j1 = std::min(volume.size[1], r.j1 + kRingOuter);
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      if (i >= r.i0 - kRingInner && i < r.i1 + kRingInner && j >= r.j0 - kRingInner && j < r.j1 + kRingInner) continue;
      if (labels.at(i, j, labelK) == 0) values.push_back(volume.at(i, j, k));
    }
  if (values.empty()) return -1024;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

CervicalFace cervicalFace(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int tipSlice,
                          double iso) {
  CervicalFace f;
  f.air = std::min(ringMedian(volume, labels, r, tipSlice, tipSlice), iso - 1);
  f.plaster = 2 * iso - f.air;
  return f;
}

double CervicalFace::crownLevel(const Volume& volume, const ToothLabels& labels, const ToothRegion& r, int k,
                                int labelK) const {
  const double baseShare = std::clamp((ringMedian(volume, labels, r, k, labelK) - air) / (plaster - air), 0.0, 1.0);
  return air + (1 - baseShare) * (plaster - air);
}

}  // namespace divitor::ortho
