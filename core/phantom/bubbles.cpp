#include "core/phantom/bubbles.h"

#include "core/phantom/random_stream.h"

namespace divitor::phantom {

void placeBubbles(const Solid& host, const ReferenceMark& mark, int count, uint64_t seed, const std::string& label,
                  std::vector<Sphere>& bubbles, double radiusScale) {
  RandomStream random(seed, label);
  const size_t first = bubbles.size();
  const Box3 b = box(host);
  for (int attempt = 0; attempt < 20000 && static_cast<int>(bubbles.size() - first) < count; ++attempt) {
    const Sphere s{{random.uniform(b.lo.x, b.hi.x), random.uniform(b.lo.y, b.hi.y), random.uniform(b.lo.z, b.hi.z)},
                   random.uniform(0.5, 1.1) * radiusScale};
    if (bound(host, s.centre) > -(s.radius + kBubbleMargin)) continue;
    if (bound(mark.needle, s.centre) < s.radius + kBubbleMargin) continue;
    bool clear = true;
    for (const Sphere& o : bubbles) clear = clear && norm(o.centre - s.centre) > o.radius + s.radius + kBubbleMargin;
    if (clear) bubbles.push_back(s);
  }
}

}  // namespace divitor::phantom
