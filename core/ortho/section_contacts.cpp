#include "core/ortho/section_contacts.h"

#include <algorithm>
#include <limits>

namespace divitor::ortho {

namespace {

struct Nearest {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 point{};
};

// Nearest point of every segment of the loops (closing segment of closed loops included).
Nearest nearestOn(const std::vector<SectionLoop>& loops, Vec3 p) {
  Nearest best;
  for (const auto& loop : loops) {
    const size_t n = loop.points.size();
    const size_t segments = loop.closed ? n : (n > 0 ? n - 1 : 0);
    for (size_t i = 0; i < segments; ++i) {
      const Vec3 q = closestOnSegment(p, loop.points[i], loop.points[(i + 1) % n]);
      if (const double d = norm(q - p); d < best.distance) best = {d, q};
    }
    if (n == 1 && norm(loop.points[0] - p) < best.distance) best = {norm(loop.points[0] - p), loop.points[0]};
  }
  return best;
}

}  // namespace

SectionContacts findSectionContacts(const std::vector<SectionLoop>& maxillary, const std::vector<SectionLoop>& mandible,
                                    double tolerance) {
  SectionContacts out;
  out.closest.distance = std::numeric_limits<double>::infinity();
  for (const auto& loop : maxillary) {
    const size_t n = loop.points.size();
    std::vector<Nearest> nearest(n);
    for (size_t i = 0; i < n; ++i) {
      nearest[i] = nearestOn(mandible, loop.points[i]);
      if (nearest[i].distance < out.closest.distance)
        out.closest = {loop.points[i], nearest[i].point, nearest[i].distance, 0};
    }
    // Runs of consecutive points within the tolerance; a closed loop's run may wrap.
    std::vector<char> in(n);
    for (size_t i = 0; i < n; ++i) in[i] = nearest[i].distance <= tolerance;
    size_t start = 0;  // on a closed loop, begin after a run that wraps round the first point
    if (loop.closed && !std::all_of(in.begin(), in.end(), [](char c) { return c != 0; }))
      while (in[start]) ++start;
    for (size_t k = 0; k < n;) {
      const size_t i = (start + k) % n;
      if (!in[i]) {
        ++k;
        continue;
      }
      SectionContact c;
      c.distance = std::numeric_limits<double>::infinity();
      size_t prev = i;
      for (; k < n && in[(start + k) % n]; ++k) {
        const size_t j = (start + k) % n;
        if (j != prev) c.length += norm(loop.points[j] - loop.points[prev]);
        prev = j;
        if (nearest[j].distance < c.distance) {
          c.distance = nearest[j].distance;
          c.maxillaryPoint = loop.points[j];
          c.mandiblePoint = nearest[j].point;
        }
      }
      out.contacts.push_back(c);
    }
  }
  return out;
}

}  // namespace divitor::ortho
