#include "core/mesh/polygon_triangulation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <unordered_map>

#include "core/error/error.h"
#include "core/mesh/predicates.h"

namespace divitor {

namespace {

// One vertex of the polygon being clipped: a circular doubly linked list, plus a second
// list sorted along a z-order curve that limits the ear test to nearby points (earcut).
struct Node {
  uint32_t i = 0;  // index into the concatenated loops
  double x = 0, y = 0;
  Node* prev = nullptr;
  Node* next = nullptr;
  uint32_t z = 0;
  Node* prevZ = nullptr;
  Node* nextZ = nullptr;
};

// A point dropped as collinear (or a bridge duplicate) while clipping: re-inserted into
// the triangle that took its edge afterwards, so that every loop edge is kept.
struct Dropped {
  uint32_t p, prev, next;
};

// Positive when (p, q, r) turn left. Exact sign (Shewchuk's orient2d).
double turn(const Node* p, const Node* q, const Node* r) { return orient2d({p->x, p->y}, {q->x, q->y}, {r->x, r->y}); }
bool samePlace(const Node* a, const Node* b) { return a->x == b->x && a->y == b->y; }

class EarClipper {
 public:
  EarClipper(std::vector<Triangle>& out) : out_(out) {}

  Node* addLoop(const std::vector<Vec2>& loop, uint32_t firstIndex) {
    Node* last = nullptr;
    for (size_t k = 0; k < loop.size(); ++k) last = insert(firstIndex + static_cast<uint32_t>(k), loop[k], last);
    return last;
  }

  void setBounds(double minX, double minY, double size, size_t pointCount) {
    // Brute force is faster on small polygons.
    if (pointCount <= 80 || size <= 0) return;
    minX_ = minX;
    minY_ = minY;
    invSize_ = 32767.0 / size;
  }

  // Bridges each hole to the outer boundary, leftmost holes first (Eberly).
  Node* eliminateHoles(Node* outer, std::vector<Node*> holes) {
    for (auto& h : holes) h = leftmost(h);
    std::sort(holes.begin(), holes.end(), [](const Node* a, const Node* b) { return a->x < b->x || (a->x == b->x && a->y < b->y); });
    for (Node* h : holes) outer = eliminateHole(h, outer);
    return outer;
  }

  void run(Node* start) {
    const size_t first = out_.size();
    clip(start, 0);
    repairDropped(first);
  }

 private:
  Node* insert(uint32_t i, Vec2 p, Node* last) {
    Node& n = pool_.emplace_back();
    n.i = i;
    n.x = p.x;
    n.y = p.y;
    if (!last) {
      n.prev = n.next = &n;
    } else {
      n.next = last->next;
      n.prev = last;
      last->next->prev = &n;
      last->next = &n;
    }
    return &n;
  }

  static void unlink(Node* p) {
    p->next->prev = p->prev;
    p->prev->next = p->next;
    if (p->prevZ) p->prevZ->nextZ = p->nextZ;
    if (p->nextZ) p->nextZ->prevZ = p->prevZ;
  }

  void drop(Node* p) {
    dropped_.push_back({p->i, p->prev->i, p->next->i});
    unlink(p);
  }

  // Removes duplicate and collinear points between start and end; they are recorded and
  // put back into the triangulation at the end.
  Node* filterPoints(Node* start, Node* end = nullptr) {
    if (!start) return start;
    if (!end) end = start;
    Node* p = start;
    bool again = false;
    do {
      again = false;
      if (samePlace(p, p->next) || turn(p->prev, p, p->next) == 0) {
        drop(p);
        p = end = p->prev;
        if (p == p->next) break;
        again = true;
      } else {
        p = p->next;
      }
    } while (again || p != end);
    return end;
  }

  void emit(const Node* a, const Node* b, const Node* c) { out_.push_back({a->i, b->i, c->i}); }

  void clip(Node* ear, int pass) {
    if (!ear) return;
    if (pass == 0 && invSize_ > 0) indexCurve(ear);
    Node* stop = ear;
    while (ear->prev != ear->next) {
      Node* prev = ear->prev;
      Node* next = ear->next;
      if (invSize_ > 0 ? isEarHashed(ear) : isEar(ear)) {
        emit(prev, ear, next);
        unlink(ear);
        // Skipping the next vertex gives fewer slivers.
        ear = next->next;
        stop = next->next;
        continue;
      }
      ear = next;
      if (ear == stop) {
        if (pass == 0) {
          clip(filterPoints(ear), 1);
        } else if (pass == 1) {
          ear = cureLocalIntersections(filterPoints(ear));
          clip(ear, 2);
        } else {
          splitAndClip(ear);
        }
        break;
      }
    }
    // Whatever remains (two nodes) is a degenerate sliver: its points were all used.
  }

  bool isEar(const Node* ear) const {
    const Node* a = ear->prev;
    const Node* b = ear;
    const Node* c = ear->next;
    if (turn(a, b, c) <= 0) return false;  // reflex or flat
    const double x0 = std::min({a->x, b->x, c->x}), x1 = std::max({a->x, b->x, c->x});
    const double y0 = std::min({a->y, b->y, c->y}), y1 = std::max({a->y, b->y, c->y});
    for (const Node* p = c->next; p != a; p = p->next) {
      if (blocks(p, a, b, c, x0, y0, x1, y1)) return false;
    }
    return true;
  }

  // p lies in the triangle abc (boundary included) and is reflex or flat: abc is no ear.
  static bool blocks(const Node* p, const Node* a, const Node* b, const Node* c, double x0, double y0, double x1,
                     double y1) {
    if (p == a || p == b || p == c) return false;
    if (p->x < x0 || p->x > x1 || p->y < y0 || p->y > y1) return false;
    if (samePlace(p, a)) return false;  // a bridge duplicate of the corner (earcut 3)
    return pointInTriangle(a, b, c, p) && turn(p->prev, p, p->next) <= 0;
  }

  static bool pointInTriangle(const Node* a, const Node* b, const Node* c, const Node* p) {
    return turn(a, b, p) >= 0 && turn(b, c, p) >= 0 && turn(c, a, p) >= 0;
  }

  bool isEarHashed(const Node* ear) const {
    const Node* a = ear->prev;
    const Node* b = ear;
    const Node* c = ear->next;
    if (turn(a, b, c) <= 0) return false;
    const double x0 = std::min({a->x, b->x, c->x}), x1 = std::max({a->x, b->x, c->x});
    const double y0 = std::min({a->y, b->y, c->y}), y1 = std::max({a->y, b->y, c->y});
    const uint32_t minZ = zOrder(x0, y0), maxZ = zOrder(x1, y1);
    const Node* p = ear->prevZ;
    const Node* n = ear->nextZ;
    while (p && p->z >= minZ && n && n->z <= maxZ) {
      if (blocks(p, a, b, c, x0, y0, x1, y1)) return false;
      p = p->prevZ;
      if (blocks(n, a, b, c, x0, y0, x1, y1)) return false;
      n = n->nextZ;
    }
    for (; p && p->z >= minZ; p = p->prevZ)
      if (blocks(p, a, b, c, x0, y0, x1, y1)) return false;
    for (; n && n->z <= maxZ; n = n->nextZ)
      if (blocks(n, a, b, c, x0, y0, x1, y1)) return false;
    return true;
  }

  uint32_t zOrder(double px, double py) const {
    auto spread = [](uint32_t v) {
      v = (v | (v << 8)) & 0x00FF00FFu;
      v = (v | (v << 4)) & 0x0F0F0F0Fu;
      v = (v | (v << 2)) & 0x33333333u;
      v = (v | (v << 1)) & 0x55555555u;
      return v;
    };
    const auto qx = static_cast<uint32_t>(std::clamp((px - minX_) * invSize_, 0.0, 32767.0));
    const auto qy = static_cast<uint32_t>(std::clamp((py - minY_) * invSize_, 0.0, 32767.0));
    return spread(qx) | (spread(qy) << 1);
  }

  void indexCurve(Node* start) {
    std::vector<Node*> nodes;
    Node* p = start;
    do {
      p->z = zOrder(p->x, p->y);
      nodes.push_back(p);
      p = p->next;
    } while (p != start);
    std::stable_sort(nodes.begin(), nodes.end(), [](const Node* a, const Node* b) { return a->z < b->z; });
    for (size_t k = 0; k < nodes.size(); ++k) {
      nodes[k]->prevZ = k > 0 ? nodes[k - 1] : nullptr;
      nodes[k]->nextZ = k + 1 < nodes.size() ? nodes[k + 1] : nullptr;
    }
  }

  // Only for input that violates the preconditions (self-touching after bridging): clips
  // a local self-intersection a-p-p.next-b as one triangle.
  Node* cureLocalIntersections(Node* start) {
    if (!start) return start;
    Node* p = start;
    do {
      Node* a = p->prev;
      Node* b = p->next->next;
      if (!samePlace(a, b) && intersects(a, p, p->next, b) && locallyInside(a, b) && locallyInside(b, a)) {
        emit(a, p, b);
        unlink(p);
        unlink(p->next);
        p = start = b;
      }
      p = p->next;
    } while (p != start);
    return filterPoints(p);
  }

  // Splits the polygon along a valid diagonal and clips both halves.
  void splitAndClip(Node* start) {
    Node* a = start;
    do {
      for (Node* b = a->next->next; b != a->prev; b = b->next) {
        if (a->i != b->i && isValidDiagonal(a, b)) {
          Node* c = split(a, b);
          a = filterPoints(a, a->next);
          c = filterPoints(c, c->next);
          clip(a, 0);
          clip(c, 0);
          return;
        }
      }
      a = a->next;
    } while (a != start);
  }

  static int sign(double v) { return (v > 0) - (v < 0); }
  static bool onSegment(const Node* p, const Node* q, const Node* r) {
    return q->x <= std::max(p->x, r->x) && q->x >= std::min(p->x, r->x) && q->y <= std::max(p->y, r->y) &&
           q->y >= std::min(p->y, r->y);
  }
  static bool intersects(const Node* p1, const Node* q1, const Node* p2, const Node* q2) {
    const int o1 = sign(turn(p1, q1, p2)), o2 = sign(turn(p1, q1, q2));
    const int o3 = sign(turn(p2, q2, p1)), o4 = sign(turn(p2, q2, q1));
    if (o1 != o2 && o3 != o4) return true;
    if (o1 == 0 && onSegment(p1, p2, q1)) return true;
    if (o2 == 0 && onSegment(p1, q2, q1)) return true;
    if (o3 == 0 && onSegment(p2, p1, q2)) return true;
    if (o4 == 0 && onSegment(p2, q1, q2)) return true;
    return false;
  }
  static bool intersectsPolygon(const Node* a, const Node* b) {
    const Node* p = a;
    do {
      if (p->i != a->i && p->next->i != a->i && p->i != b->i && p->next->i != b->i && intersects(p, p->next, a, b))
        return true;
      p = p->next;
    } while (p != a);
    return false;
  }
  // The diagonal ab starts into the polygon's interior at a.
  static bool locallyInside(const Node* a, const Node* b) {
    return turn(a->prev, a, a->next) > 0 ? turn(a, b, a->next) <= 0 && turn(a, a->prev, b) <= 0
                                          : turn(a, b, a->prev) > 0 || turn(a, a->next, b) > 0;
  }
  static bool middleInside(const Node* a, const Node* b) {
    const Node* p = a;
    bool inside = false;
    const double px = (a->x + b->x) / 2, py = (a->y + b->y) / 2;
    do {
      if (((p->y > py) != (p->next->y > py)) && p->next->y != p->y &&
          (px < (p->next->x - p->x) * (py - p->y) / (p->next->y - p->y) + p->x))
        inside = !inside;
      p = p->next;
    } while (p != a);
    return inside;
  }
  static bool isValidDiagonal(const Node* a, const Node* b) {
    return a->next->i != b->i && a->prev->i != b->i && !intersectsPolygon(a, b) &&
           ((locallyInside(a, b) && locallyInside(b, a) && middleInside(a, b) &&
             (turn(a->prev, a, b->prev) != 0 || turn(a, b->prev, b) != 0)) ||
            (samePlace(a, b) && turn(a->prev, a, a->next) < 0 && turn(b->prev, b, b->next) < 0));
  }

  // Links a to b by a diagonal, splitting the ring in two; returns the second ring's node.
  Node* split(Node* a, Node* b) {
    Node& a2 = pool_.emplace_back(*a);
    Node& b2 = pool_.emplace_back(*b);
    a2.prevZ = a2.nextZ = b2.prevZ = b2.nextZ = nullptr;
    Node* an = a->next;
    Node* bp = b->prev;
    a->next = b;
    b->prev = a;
    a2.next = an;
    an->prev = &a2;
    b2.next = &a2;
    a2.prev = &b2;
    bp->next = &b2;
    b2.prev = bp;
    return &b2;
  }

  static Node* leftmost(Node* start) {
    Node* p = start;
    Node* best = start;
    do {
      if (p->x < best->x || (p->x == best->x && p->y < best->y)) best = p;
      p = p->next;
    } while (p != start);
    return best;
  }

  Node* eliminateHole(Node* hole, Node* outer) {
    Node* bridge = findHoleBridge(hole, outer);
    if (!bridge) return outer;  // cannot happen when the hole is inside the outer loop
    Node* bridgeReverse = split(bridge, hole);
    filterPoints(bridgeReverse, bridgeReverse->next);
    return filterPoints(bridge, bridge->next);
  }

  // Eberly: cast a ray from the hole's leftmost point to the left; the nearest edge it hits
  // gives a candidate, replaced by the reflex point of smallest angle inside the triangle.
  static Node* findHoleBridge(const Node* hole, Node* outer) {
    Node* p = outer;
    const double hx = hole->x, hy = hole->y;
    double qx = -std::numeric_limits<double>::infinity();
    Node* m = nullptr;
    do {
      if (hy <= p->y && hy >= p->next->y && p->next->y != p->y) {
        const double x = p->x + (hy - p->y) * (p->next->x - p->x) / (p->next->y - p->y);
        if (x <= hx && x > qx) {
          qx = x;
          m = p->x < p->next->x ? p : p->next;
          if (x == hx) return m;
        }
      }
      p = p->next;
    } while (p != outer);
    if (!m) return nullptr;
    const Node* stop = m;
    const double mx = m->x, my = m->y;
    double tanMin = std::numeric_limits<double>::infinity();
    p = m;
    do {
      if (hx >= p->x && p->x >= mx && hx != p->x &&
          pointInTriangleXY(hy < my ? hx : qx, hy, mx, my, hy < my ? qx : hx, hy, p->x, p->y)) {
        const double tan = std::abs(hy - p->y) / (hx - p->x);
        if (locallyInside(p, hole) &&
            (tan < tanMin || (tan == tanMin && (p->x > m->x || (p->x == m->x && sectorContainsSector(m, p)))))) {
          m = p;
          tanMin = tan;
        }
      }
      p = p->next;
    } while (p != stop);
    return m;
  }

  static bool pointInTriangleXY(double ax, double ay, double bx, double by, double cx, double cy, double px,
                                double py) {
    // Orientation-free: inside when on the same side of all three edges.
    const double d1 = orient2d({ax, ay}, {bx, by}, {px, py});
    const double d2 = orient2d({bx, by}, {cx, cy}, {px, py});
    const double d3 = orient2d({cx, cy}, {ax, ay}, {px, py});
    return (d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0);
  }

  static bool sectorContainsSector(const Node* m, const Node* p) {
    return turn(m->prev, m, p->prev) > 0 && turn(p->next, m, m->next) > 0;
  }

  // Puts each dropped collinear point back: the triangle holding the edge prev→next is
  // split at the point, latest drop first (earlier drops may lie on the edges it restores).
  void repairDropped(size_t firstTriangle) {
    auto key = [](uint32_t a, uint32_t b) { return (static_cast<uint64_t>(a) << 32) | b; };
    std::unordered_map<uint64_t, size_t> edgeOwner;
    auto index = [&](size_t t) {
      const Triangle& tri = out_[t];
      for (int k = 0; k < 3; ++k) edgeOwner[key(tri[static_cast<size_t>(k)], tri[static_cast<size_t>((k + 1) % 3)])] = t;
    };
    for (size_t t = firstTriangle; t < out_.size(); ++t) index(t);
    for (auto d = dropped_.rbegin(); d != dropped_.rend(); ++d) {
      if (d->p == d->prev || d->p == d->next || d->prev == d->next) continue;  // bridge duplicates
      auto it = edgeOwner.find(key(d->prev, d->next));
      if (it == edgeOwner.end()) continue;
      const size_t t = it->second;
      Triangle tri = out_[t];
      while (tri[0] != d->prev) tri = {tri[1], tri[2], tri[0]};
      const uint32_t w = tri[2];
      edgeOwner.erase(it);
      out_[t] = {d->prev, d->p, w};
      out_.push_back({d->p, d->next, w});
      index(t);
      index(out_.size() - 1);
    }
    dropped_.clear();
  }

  std::vector<Triangle>& out_;
  std::deque<Node> pool_;  // stable addresses
  std::vector<Dropped> dropped_;
  double minX_ = 0, minY_ = 0, invSize_ = 0;
};

bool pointInLoop(Vec2 p, const std::vector<Vec2>& loop) {
  bool inside = false;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Vec2 a = loop[i], b = loop[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

}  // namespace

double signedArea(const std::vector<Vec2>& loop) {
  double twice = 0;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) twice += cross(loop[j], loop[i]);
  return twice / 2;
}

std::vector<Triangle> triangulatePolygonWithHoles(const std::vector<std::vector<Vec2>>& loops,
                                                  const std::string& where) {
  std::vector<double> areas(loops.size());
  std::vector<uint32_t> first(loops.size());
  uint64_t total = 0;
  for (size_t k = 0; k < loops.size(); ++k) {
    const auto& loop = loops[k];
    if (loop.size() < 3) throwBadInput(where, "loop " + std::to_string(k) + " has fewer than 3 points");
    for (const Vec2& p : loop)
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) throwBadInput(where, "loop " + std::to_string(k) + " has a non-finite point");
    areas[k] = signedArea(loop);
    if (areas[k] == 0) throwBadInput(where, "loop " + std::to_string(k) + " has zero area");
    first[k] = static_cast<uint32_t>(total);
    total += loop.size();
  }
  if (total > std::numeric_limits<uint32_t>::max()) throwBadInput(where, "too many points");

  // Each hole belongs to the smallest outer loop containing one of its points.
  std::vector<std::vector<size_t>> holesOf(loops.size());
  for (size_t h = 0; h < loops.size(); ++h) {
    if (areas[h] > 0) continue;
    size_t owner = loops.size();
    for (size_t o = 0; o < loops.size(); ++o) {
      if (areas[o] <= 0 || (owner < loops.size() && areas[o] >= areas[owner])) continue;
      if (areas[o] > -areas[h] && pointInLoop(loops[h][0], loops[o])) owner = o;
    }
    if (owner == loops.size()) throwBadInput(where, "hole loop " + std::to_string(h) + " lies in no outer loop");
    holesOf[owner].push_back(h);
  }

  std::vector<Triangle> out;
  for (size_t o = 0; o < loops.size(); ++o) {
    if (areas[o] <= 0) continue;
    EarClipper clipper(out);
    Node* outer = clipper.addLoop(loops[o], first[o]);
    double minX = loops[o][0].x, maxX = minX, minY = loops[o][0].y, maxY = minY;
    size_t count = loops[o].size();
    for (const Vec2& p : loops[o]) {
      minX = std::min(minX, p.x);
      maxX = std::max(maxX, p.x);
      minY = std::min(minY, p.y);
      maxY = std::max(maxY, p.y);
    }
    std::vector<Node*> holes;
    for (size_t h : holesOf[o]) {
      holes.push_back(clipper.addLoop(loops[h], first[h]));
      count += loops[h].size();
    }
    if (!holes.empty()) outer = clipper.eliminateHoles(outer, holes);
    clipper.setBounds(minX, minY, std::max(maxX - minX, maxY - minY), count);
    const size_t before = out.size();
    clipper.run(outer);
    // A simple polygon of n points with h holes has exactly n + 2h − 2 triangles; fewer
    // means the fallbacks gave up (loops that cross or touch).
    if (out.size() - before != count + 2 * holesOf[o].size() - 2)
      throwBadInput(where, "loop " + std::to_string(o) + " and its holes could not be triangulated (" +
                               std::to_string(out.size() - before) + " triangles for " + std::to_string(count) +
                               " points): loops cross or touch");
  }
  return out;
}

}  // namespace divitor
