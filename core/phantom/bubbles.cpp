#include "core/phantom/bubbles.h"

#include "core/phantom/random_stream.h"

namespace divitor::phantom {

std::vector<Sphere> placeBubbles(const ArchBand& base, const ReferenceMark& mark, int count, uint64_t seed,
                                 const char* label) {
  RandomStream random(seed, label);
  std::vector<Sphere> bubbles;
  const Box3 b = box(Solid{base});
  for (int attempt = 0; attempt < 20000 && static_cast<int>(bubbles.size()) < count; ++attempt) {
    const Sphere s{{random.uniform(b.lo.x, b.hi.x), random.uniform(b.lo.y, b.hi.y), random.uniform(b.lo.z, b.hi.z)},
                   random.uniform(0.5, 1.1)};
    if (bound(base, s.centre) > -(s.radius + kBubbleMargin)) continue;
    if (bound(mark.needle, s.centre) < s.radius + kBubbleMargin) continue;
    bool clear = true;
    for (const Sphere& o : bubbles) clear = clear && norm(o.centre - s.centre) > o.radius + s.radius + kBubbleMargin;
    if (clear) bubbles.push_back(s);
  }
  return bubbles;
}

}  // namespace divitor::phantom
