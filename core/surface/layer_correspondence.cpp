#include "core/surface/layer_correspondence.h"

#include <algorithm>
#include <functional>
#include <numeric>

#include "core/contour/polygon_overlap.h"

namespace divitor::surface {

using contour::Layer;

const char* eventName(EventKind kind) {
  switch (kind) {
    case EventKind::OneToOne: return "one-to-one";
    case EventKind::SimpleDivision: return "simple division";
    case EventKind::ComplexDivision: return "complex division";
    case EventKind::SimpleMerge: return "simple merge";
    case EventKind::ComplexMerge: return "complex merge";
    case EventKind::ManyToMany: return "many-to-many";
    case EventKind::Birth: return "birth";
    case EventKind::Death: return "death";
  }
  return "?";
}

namespace {

std::vector<contour::Region> regionsOf(const Layer& layer) {
  std::vector<contour::Region> r(layer.contours.size());
  for (size_t i = 0; i < layer.contours.size(); ++i) r[i].push_back(&layer.contours[i].points);
  for (const auto& c : layer.contours)
    if (c.parent >= 0) r[static_cast<size_t>(c.parent)].push_back(&c.points);
  return r;
}

}  // namespace

std::vector<Overlap> contourOverlaps(const Layer& lower, const Layer& upper, double lineSpacing) {
  const auto ra = regionsOf(lower), rb = regionsOf(upper);
  std::vector<contour::Box2> bb(upper.contours.size());
  for (size_t j = 0; j < upper.contours.size(); ++j) bb[j] = contour::boundsOf(upper.contours[j].points);
  std::vector<Overlap> out;
  for (size_t i = 0; i < lower.contours.size(); ++i) {
    const contour::Box2 ba = contour::boundsOf(lower.contours[i].points);
    for (size_t j = 0; j < upper.contours.size(); ++j) {
      if (lower.contours[i].hole != upper.contours[j].hole || !ba.overlaps(bb[j])) continue;
      const double a = contour::overlapArea(ra[i], rb[j], lineSpacing);
      if (a > 0) out.push_back({static_cast<int>(i), static_cast<int>(j), a});
    }
  }
  return out;
}

std::vector<LayerEvent> classifyEvents(const Layer& lower, const Layer& upper, const std::vector<Overlap>& overlaps) {
  const int nl = static_cast<int>(lower.contours.size()), nu = static_cast<int>(upper.contours.size());
  // Union-find over lower (0..nl-1) and upper (nl..nl+nu-1) contours.
  std::vector<int> root(static_cast<size_t>(nl + nu));
  std::iota(root.begin(), root.end(), 0);
  std::function<int(int)> find = [&](int x) {
    while (root[static_cast<size_t>(x)] != x) x = root[static_cast<size_t>(x)] = root[static_cast<size_t>(root[static_cast<size_t>(x)])];
    return x;
  };
  for (const auto& o : overlaps) root[static_cast<size_t>(find(o.lower))] = find(nl + o.upper);
  std::vector<int> groupOf(static_cast<size_t>(nl + nu), -1);
  std::vector<LayerEvent> events;
  for (int x = 0; x < nl + nu; ++x) {
    const int r = find(x);
    if (groupOf[static_cast<size_t>(r)] < 0) {
      groupOf[static_cast<size_t>(r)] = static_cast<int>(events.size());
      events.emplace_back();
    }
    LayerEvent& e = events[static_cast<size_t>(groupOf[static_cast<size_t>(r)])];
    if (x < nl) e.lower.push_back(x);
    else e.upper.push_back(x - nl);
  }
  for (auto& e : events) {
    const size_t a = e.lower.size(), b = e.upper.size();
    if (a == 0) e.kind = EventKind::Birth;
    else if (b == 0) e.kind = EventKind::Death;
    else if (a == 1 && b == 1) e.kind = EventKind::OneToOne;
    else if (a == 1) e.kind = b == 2 ? EventKind::SimpleDivision : EventKind::ComplexDivision;
    else if (b == 1) e.kind = a == 2 ? EventKind::SimpleMerge : EventKind::ComplexMerge;
    else e.kind = EventKind::ManyToMany;
  }
  return events;
}

}  // namespace divitor::surface
