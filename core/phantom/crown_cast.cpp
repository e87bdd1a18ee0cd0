#include "core/phantom/crown_cast.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <regex>
#include <set>

#include "core/error/error.h"
#include "core/geometry/polynomial_fit.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/plane_cut.h"

namespace divitor::phantom {

namespace {

constexpr double kContactDepth = 0.15;  // README "Measurements": extreme points
constexpr double kSummitDepth = 0.25;   // highest point and cusp tips
constexpr double kPathStep = 0.5;       // mm between the sweep's rings
constexpr double kProfileStep = 1.0;    // mm, longest edge across a profile's top and bottom
constexpr double kFlankSlope = 0.3;     // the ridge widens by this much per mm down its flanks
constexpr double kInnerReach = 0.8;     // reach towards a centre of curvature, as a fraction of the radius

int position(int fdi) { return fdi % 10; }
bool rightSide(int fdi) { return fdi / 10 == 1 || fdi / 10 == 4; }
int archOrderKey(int fdi) { return rightSide(fdi) ? -position(fdi) : position(fdi); }
Jaw jawOf(int fdi) { return fdi / 10 <= 2 ? Jaw::Maxillary : Jaw::Mandible; }

Mesh transformed(const Mesh& m, const RigidTransform& t) {
  Mesh out = m;
  for (Vec3& v : out.vertices) v = t.apply(v);
  return out;
}

Vec3 surfaceCentroid(const Mesh& m) {
  Vec3 sum{};
  double area = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const double w = norm(cross(b - a, c - a)) / 2;
    sum += (a + b + c) * (w / 3);
    area += w;
  }
  return area > 0 ? sum / area : Vec3{};
}

struct Directions {
  Vec3 distal, buccal, crown;
};

// README "Measurements", arch curve: w(u) of degree min(4, n−1) through the centres in the
// plane, u across the arch from the right side's teeth to the left's.
std::vector<Directions> archDirections(const std::vector<Vec3>& centres, const std::vector<int>& fdis, Vec3 crown) {
  auto inPlane = [&](Vec3 v) { return v - crown * dot(v, crown); };
  Vec3 right{}, left{};
  int nr = 0, nl = 0;
  for (size_t i = 0; i < centres.size(); ++i) {
    if (rightSide(fdis[i])) ++nr, right += centres[i];
    else ++nl, left += centres[i];
  }
  Vec3 across = nr > 0 && nl > 0 ? inPlane(left / nl - right / nr) : Vec3{};
  if (norm(across) < 1.0) across = inPlane({1, 0, 0});
  across = normalized(across);
  const Vec3 depth = normalized(cross(crown, across));
  constexpr double kScale = 20;  // mm: keeps the normal equations well conditioned
  double mean = 0;
  for (const Vec3& c : centres) mean += dot(c, across);
  mean /= static_cast<double>(centres.size());
  std::vector<double> u, w;
  for (const Vec3& c : centres) {
    u.push_back((dot(c, across) - mean) / kScale);
    w.push_back(dot(c, depth) / kScale);
  }
  std::vector<double> coef;
  for (int degree = std::min<int>(4, static_cast<int>(centres.size()) - 1); degree >= 1 && coef.empty(); --degree)
    coef = fitPolynomial(u, w, degree);
  double curvature = 0;
  for (double x : u) curvature += coef.empty() ? 0 : polynomialDerivative(coef, x, 2);
  const Vec3 opens = curvature >= 0 ? depth : -depth;
  std::vector<Directions> out;
  for (size_t i = 0; i < centres.size(); ++i) {
    const double slope = coef.empty() ? 0 : polynomialDerivative(coef, u[i], 1);
    const Vec3 tangent = normalized(across + depth * slope);
    const Vec3 distal = rightSide(fdis[i]) ? -tangent : tangent;
    Vec3 buccal = normalized(cross(crown, distal));
    if (dot(buccal, opens) > 0) buccal = -buccal;
    out.push_back({distal, buccal, crown});
  }
  return out;
}

std::pair<double, double> extent(const Mesh& m, Vec3 dir) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Vec3& v : m.vertices) {
    lo = std::min(lo, dot(v, dir));
    hi = std::max(hi, dot(v, dir));
  }
  return {lo, hi};
}

Vec3 footprintCentre(const Mesh& m, const Directions& d) {
  const auto [l0, h0] = extent(m, d.distal);
  const auto [l1, h1] = extent(m, d.buccal);
  const auto [l2, h2] = extent(m, d.crown);
  return d.distal * ((l0 + h0) / 2) + d.buccal * ((l1 + h1) / 2) + d.crown * ((l2 + h2) / 2);
}

// The area centroid of the surface within `depth` of the extreme plane along dir (each
// face clipped at that depth; with `keep`, only faces whose corners it all accepts), set
// onto that plane.
Vec3 extremePoint(const Mesh& m, Vec3 dir, double depth, const std::function<bool(Vec3)>& keep = {}) {
  double top = -INFINITY;
  Vec3 best{};
  for (const Vec3& v : m.vertices)
    if ((!keep || keep(v)) && dot(v, dir) > top) top = dot(v, dir), best = v;
  const double floor = top - depth;
  Vec3 sum{};
  double area = 0;
  for (const Triangle& t : m.triangles) {
    if (keep && !(keep(m.vertices[t[0]]) && keep(m.vertices[t[1]]) && keep(m.vertices[t[2]]))) continue;
    Vec3 part[4];  // the face above the floor: up to four corners
    int n = 0;
    for (size_t c = 0; c < 3; ++c) {
      const Vec3 a = m.vertices[t[c]], b = m.vertices[t[(c + 1) % 3]];
      const double ha = dot(a, dir) - floor, hb = dot(b, dir) - floor;
      if (ha >= 0) part[n++] = a;
      if ((ha >= 0) != (hb >= 0)) part[n++] = a + (b - a) * (ha / (ha - hb));
    }
    for (int k = 1; k + 1 < n; ++k) {
      const double w = norm(cross(part[k] - part[0], part[k + 1] - part[0])) / 2;
      sum += (part[0] + part[k] + part[k + 1]) * (w / 3);
      area += w;
    }
  }
  const Vec3 p = area > 0 ? sum / area : best;
  return p + dir * (top - dot(p, dir));
}

std::vector<Directions> refinedDirections(const std::vector<const Mesh*>& meshes, const std::vector<int>& fdis, Vec3 crown) {
  std::vector<Vec3> centres;
  for (const Mesh* m : meshes) centres.push_back(surfaceCentroid(*m));
  for (int pass = 0; pass < 2; ++pass) {  // README: refitted twice through the footprint centres
    const auto dirs = archDirections(centres, fdis, crown);
    for (size_t i = 0; i < meshes.size(); ++i) centres[i] = footprintCentre(*meshes[i], dirs[i]);
  }
  return archDirections(centres, fdis, crown);
}

struct Tips {
  Vec3 highest, cusp;
  std::optional<Vec3> mesiobuccal, buccal;
};

Tips cuspTips(const Mesh& m, int fdi, const Directions& d) {
  Tips t;
  t.highest = extremePoint(m, d.crown, kSummitDepth);
  const Vec3 c = footprintCentre(m, d);
  const int pos = position(fdi);
  if (pos >= 6) {
    t.mesiobuccal = extremePoint(m, d.crown, kSummitDepth,
                                 [&](Vec3 p) { return dot(p - c, d.distal) < 0 && dot(p - c, d.buccal) > 0; });
    t.cusp = *t.mesiobuccal;
  } else if (pos >= 4) {
    t.buccal = extremePoint(m, d.crown, kSummitDepth, [&](Vec3 p) { return dot(p - c, d.buccal) > 0; });
    t.cusp = *t.buccal;
  } else {
    t.cusp = t.highest;
  }
  return t;
}

// Least squares z = a·x + b·y + c: the unit normal (−a, −b, 1) turned to `up`.
Vec3 fitPlaneNormal(const std::vector<Vec3>& p, Vec3 up) {
  double m[3][4] = {};
  for (const Vec3& q : p) {
    const double r[3] = {q.x, q.y, 1};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i][j] += r[i] * r[j];
      m[i][3] += r[i] * q.z;
    }
  }
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 3; ++r)
      if (std::fabs(m[r][col]) > std::fabs(m[pivot][col])) pivot = r;
    for (int c = 0; c < 4; ++c) std::swap(m[col][c], m[pivot][c]);
    if (std::fabs(m[col][col]) < 1e-12) return up;
    for (int r = 0; r < 3; ++r) {
      if (r == col) continue;
      const double f = m[r][col] / m[col][col];
      for (int c = 0; c < 4; ++c) m[r][c] -= f * m[col][c];
    }
  }
  const double a = m[0][3] / m[0][0], b = m[1][3] / m[1][1];
  Vec3 n = normalized(Vec3{-a, -b, 1});
  if (dot(n, up) < 0) n = -n;
  return n;
}

double angleDeg(Vec3 a, Vec3 b) {
  return std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / std::numbers::pi;
}

// The least rotation taking unit a onto unit b (Rodrigues).
Mat3 rotationOnto(Vec3 a, Vec3 b) {
  const Vec3 v = cross(a, b);
  const double s2 = dot(v, v), c = dot(a, b);
  Mat3 r;
  if (s2 < 1e-24) return r;
  Mat3 k;
  k.m = {0, -v.z, v.y, v.z, 0, -v.x, -v.y, v.x, 0};
  const Mat3 k2 = k * k;
  const double f = (1 - c) / s2;
  for (size_t i = 0; i < 9; ++i) r.m[i] += k.m[i] + k2.m[i] * f;
  return r;
}

void requireClosed(Mesh& m, const std::string& file) {
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (const Triangle& t : m.triangles)
    for (int e = 0; e < 3; ++e) ++edges[{t[static_cast<size_t>(e)], t[static_cast<size_t>((e + 1) % 3)]}];
  size_t open = 0;
  for (const auto& [e, count] : edges) {
    const auto back = edges.find({e.second, e.first});
    if (count != 1 || back == edges.end() || back->second != 1) ++open;
  }
  if (open > 0)
    throwBadInput(file, "the crown is not a closed, consistently oriented mesh (" + std::to_string(open) +
                            " edges without exactly one opposite edge)");
  if (signedVolume(m) < 0)
    for (Triangle& t : m.triangles) std::swap(t[1], t[2]);
}

std::vector<Vec2> chaikin(std::vector<Vec2> p, int rounds) {
  for (int r = 0; r < rounds; ++r) {
    std::vector<Vec2> q{p.front()};
    for (size_t i = 0; i + 1 < p.size(); ++i) {
      q.push_back(p[i] * 0.75 + p[i + 1] * 0.25);
      q.push_back(p[i] * 0.25 + p[i + 1] * 0.75);
    }
    q.push_back(p.back());
    p = std::move(q);
  }
  return p;
}

std::vector<Vec2> resample(const std::vector<Vec2>& p, double step) {
  std::vector<double> s{0};
  for (size_t i = 1; i < p.size(); ++i) s.push_back(s.back() + norm(p[i] - p[i - 1]));
  const int n = std::max(2, static_cast<int>(std::ceil(s.back() / step)) + 1);
  std::vector<Vec2> out;
  size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const double at = s.back() * k / (n - 1);
    while (seg + 2 < p.size() && s[seg + 1] < at) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double t = len > 0 ? std::clamp((at - s[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(p[seg] * (1 - t) + p[seg + 1] * t);
  }
  return out;
}

// n + 1 points from a to b.
void appendEdge(std::vector<Vec2>& out, Vec2 a, Vec2 b, int n) {
  for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
}

}  // namespace

void CrownCastOptions::validate() const {
  auto check = [](bool ok, const char* option, const char* range) {
    if (!ok) throwUsage(std::string("option --") + option + ": out of range (" + range + ")");
  };
  check(baseThickness >= 2 && baseThickness <= 40, "base-thickness", "2..40 mm");
  check(ridgeHeight >= 0 && ridgeHeight <= 20, "ridge-height", "0..20 mm");
  check(sink >= 0 && sink <= 3, "sink", "0..3 mm");
  check(ridgeMargin >= 0.2 && ridgeMargin <= 10, "ridge-margin", "0.2..10 mm");
  check(baseMargin >= 0.2 && baseMargin <= 10, "base-margin", "0.2..10 mm");
  check(endExtension >= 0 && endExtension <= 20, "end-extension", "0..20 mm");
}

std::vector<CrownFile> findCrownFiles(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throwBadInput(dir.string(), "not a folder of crown meshes");
  static const std::regex fdiPattern("FDI=([1-4][1-8])(?![0-9])");
  std::map<int, std::filesystem::path> byFdi;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".obj" && ext != ".stl" && ext != ".ply")) continue;
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!std::regex_search(name, m, fdiPattern)) continue;
    const int fdi = std::stoi(m[1].str());
    if (!byFdi.emplace(fdi, entry.path()).second)
      throwBadInput(dir.string(), "tooth " + std::to_string(fdi) + " twice: " + byFdi[fdi].filename().string() +
                                      " and " + name);
  }
  if (ec) throwIo(dir.string(), "cannot list the folder: " + ec.message());
  if (byFdi.empty()) throwBadInput(dir.string(), "no crown mesh named ...FDI=NN.obj|stl|ply");
  std::vector<CrownFile> out;
  for (const auto& [fdi, path] : byFdi) out.push_back({fdi, path});
  return out;
}

double signedVolume(const Mesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles) v += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]]));
  return v / 6;
}

Mesh sweepProfile(const std::vector<Vec2>& path, const std::vector<Vec2>& across,
                  const std::vector<std::vector<Vec2>>& profiles) {
  const size_t rings = path.size(), m = profiles.front().size();
  Mesh out;
  for (size_t k = 0; k < rings; ++k)
    for (const Vec2& q : profiles[k])
      out.vertices.push_back({path[k].x + across[k].x * q.x, path[k].y + across[k].y * q.x, q.y});
  auto v = [&](size_t k, size_t j) { return static_cast<uint32_t>(k * m + j % m); };
  for (size_t k = 0; k + 1 < rings; ++k)
    for (size_t j = 0; j < m; ++j) {
      out.triangles.push_back({v(k, j), v(k, j + 1), v(k + 1, j + 1)});
      out.triangles.push_back({v(k, j), v(k + 1, j + 1), v(k + 1, j)});
    }
  for (const size_t k : {size_t{0}, rings - 1}) {
    Vec3 c{};
    for (size_t j = 0; j < m; ++j) c += out.vertices[v(k, j)];
    const auto centre = static_cast<uint32_t>(out.vertices.size());
    out.vertices.push_back(c / static_cast<double>(m));
    for (size_t j = 0; j < m; ++j) {
      if (k == 0) out.triangles.push_back({centre, v(k, j + 1), v(k, j)});
      else out.triangles.push_back({centre, v(k, j), v(k, j + 1)});
    }
  }
  if (signedVolume(out) < 0)
    for (Triangle& t : out.triangles) std::swap(t[1], t[2]);
  return out;
}

std::vector<const Mesh*> CrownCast::solids() const {
  std::vector<const Mesh*> s{&base, &ridge};
  for (const CrownTruth& t : teeth) s.push_back(&t.mesh);
  return s;
}

Box3 CrownCast::bounds() const {
  Box3 b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const Mesh* m : solids())
    for (const Vec3& v : m->vertices) b.extend({v, v});
  return b;
}

const CrownTruth* CrownCast::tooth(int fdi) const {
  for (const CrownTruth& t : teeth)
    if (t.fdi == fdi) return &t;
  return nullptr;
}

CrownCast buildCrownCast(const std::vector<CrownFile>& files, Jaw jaw, const CrownCastOptions& options) {
  CrownCast cast;
  cast.jaw = jaw;
  cast.up = jaw == Jaw::Mandible ? 1 : -1;
  cast.options = options;
  const Vec3 up{0, 0, cast.up};

  std::vector<CrownFile> mine;
  for (const CrownFile& f : files)
    if (jawOf(f.fdi) == jaw) mine.push_back(f);
  std::sort(mine.begin(), mine.end(), [](const CrownFile& a, const CrownFile& b) { return archOrderKey(a.fdi) < archOrderKey(b.fdi); });
  if (mine.size() < 4)
    throwBadInput(files.empty() ? "crowns" : files.front().path.parent_path().string(),
                  "fewer than 4 crowns of the " + std::string(jawName(jaw)) + " (" + std::to_string(mine.size()) + ")");
  std::vector<Mesh> raw;
  std::vector<int> fdis;
  for (const CrownFile& f : mine) {
    raw.push_back(readMeshFile(f.path));
    requireClosed(raw.back(), f.path.string());
    fdis.push_back(f.fdi);
  }

  // The files' frame → O before levelling: (x, y, z) → (x, −z, y).
  RigidTransform t;
  t.rotation.m = {1, 0, 0, 0, 0, -1, 0, 1, 0};
  std::vector<Mesh> inO;
  auto cuspTipsOf = [&](const std::vector<Mesh>& meshes) {
    std::vector<const Mesh*> ptrs;
    for (const Mesh& m : meshes) ptrs.push_back(&m);
    const auto dirs = refinedDirections(ptrs, fdis, up);
    std::vector<Vec3> tips;
    for (size_t i = 0; i < meshes.size(); ++i) tips.push_back(cuspTips(meshes[i], fdis[i], dirs[i]).cusp);
    return tips;
  };
  for (int iteration = 1; iteration <= 50; ++iteration) {
    inO.clear();
    for (const Mesh& m : raw) inO.push_back(transformed(m, t));
    const Vec3 normal = fitPlaneNormal(cuspTipsOf(inO), up);
    const double turn = angleDeg(normal, up);
    const RigidTransform level{rotationOnto(normal, up), {}};
    t = level * t;
    // Through the tips' mean: the least-squares plane passes through it.
    std::vector<Mesh> levelled;
    for (const Mesh& m : raw) levelled.push_back(transformed(m, t));
    double meanZ = 0;
    const auto tips = cuspTipsOf(levelled);
    for (const Vec3& p : tips) meanZ += p.z;
    t = RigidTransform::translationBy({0, 0, -meanZ / static_cast<double>(tips.size())}) * t;
    cast.plane.iterations = iteration;
    if (turn < 1e-4) break;
  }
  cast.meshToOcclusal = t;
  inO.clear();
  for (const Mesh& m : raw) inO.push_back(transformed(m, t));
  {
    const auto tips = cuspTipsOf(inO);
    double sq = 0;
    for (const Vec3& p : tips) {
      sq += p.z * p.z;
      cast.plane.maxResidual = std::max(cast.plane.maxResidual, std::fabs(p.z));
    }
    cast.plane.rmsResidual = std::sqrt(sq / static_cast<double>(tips.size()));
    cast.plane.normalInMesh = t.rotation.transposed() * up;
    cast.plane.leanFromMeshAxisDeg = angleDeg(cast.plane.normalInMesh, {0, cast.up, 0});
    std::vector<Vec3> lowest;
    for (const Mesh& m : inO) lowest.push_back(extremePoint(m, -up, kSummitDepth));
    cast.plane.gumPlaneLeanDeg = angleDeg(fitPlaneNormal(lowest, up), up);
  }

  // Gum levels, the visible crowns, and their ground truth.
  for (size_t i = 0; i < inO.size(); ++i) {
    CrownTruth c;
    c.fdi = fdis[i];
    c.file = mine[i].path.filename().string();
    c.mesh = inO[i];
    double lowest = INFINITY;
    for (const Vec3& v : c.mesh.vertices) lowest = std::min(lowest, dot(v, up));
    c.gumLevel = cast.up * (lowest + options.sink);
    const PlaneCut cut = cutByPlane(c.mesh, Plane{{0, 0, c.gumLevel}, -up}, true);
    c.visible = cut.kept;
    // The cut face's area centroid (the largest section loop's polygon centroid).
    const SectionLoop* loop = nullptr;
    for (const SectionLoop& s : cut.sections)
      if (!loop || s.length > loop->length) loop = &s;
    if (!loop || loop->points.size() < 3) throwBadInput(c.file, "the crown does not reach its gum level");
    double area = 0, cx = 0, cy = 0;
    for (size_t k = 0; k < loop->points.size(); ++k) {
      const Vec3 a = loop->points[k], b = loop->points[(k + 1) % loop->points.size()];
      const double w = a.x * b.y - b.x * a.y;
      area += w;
      cx += (a.x + b.x) * w;
      cy += (a.y + b.y) * w;
    }
    c.cervicalPoint = std::fabs(area) > 1e-12 ? Vec3{cx / (3 * area), cy / (3 * area), c.gumLevel} : loop->points.front();
    cast.teeth.push_back(std::move(c));
  }
  std::vector<const Mesh*> visible;
  for (const CrownTruth& c : cast.teeth) visible.push_back(&c.visible);
  const auto dirs = refinedDirections(visible, fdis, up);
  for (size_t i = 0; i < cast.teeth.size(); ++i) {
    CrownTruth& c = cast.teeth[i];
    const Directions& d = dirs[i];
    c.distal = d.distal;
    c.buccal = d.buccal;
    c.crown = d.crown;
    const auto [md0, md1] = extent(c.visible, d.distal);
    const auto [vl0, vl1] = extent(c.visible, d.buccal);
    c.mesiodistal = md1 - md0;
    c.vestibulolingual = vl1 - vl0;
    c.mesialContact = extremePoint(c.visible, -d.distal, kContactDepth);
    c.distalContact = extremePoint(c.visible, d.distal, kContactDepth);
    c.buccalPoint = extremePoint(c.visible, d.buccal, kContactDepth);
    c.lingualPoint = extremePoint(c.visible, -d.buccal, kContactDepth);
    c.centre = footprintCentre(c.visible, d);
    const Tips tips = cuspTips(c.visible, c.fdi, d);
    c.highestPoint = tips.highest;
    c.cuspTip = tips.cusp;
    c.mesiobuccalCuspTip = tips.mesiobuccal;
    c.buccalCuspTip = tips.buccal;
    c.crownHeight = dot(c.highestPoint - c.cervicalPoint, up);
  }

  // The base's centre line: the footprint centres, carried on behind the last crowns, smoothed.
  std::vector<Vec2> control;
  Vec2 middle{};
  for (const CrownTruth& c : cast.teeth) {
    control.push_back({c.centre.x, c.centre.y});
    middle = middle + control.back() * (1.0 / static_cast<double>(cast.teeth.size()));
  }
  auto extend = [&](size_t last, size_t prev) {
    const Vec2 dir = Parabola::normalized2(control[last] - control[prev]);
    return control[last] + dir * (cast.teeth[last].mesiodistal / 2 + options.endExtension);
  };
  const Vec2 head = extend(0, 1), tail = extend(control.size() - 1, control.size() - 2);
  control.insert(control.begin(), head);
  control.push_back(tail);
  const std::vector<Vec2> path = resample(chaikin(control, 4), kPathStep);
  cast.archLengthOfPath = kPathStep * static_cast<double>(path.size() - 1);
  const size_t rings = path.size();
  // Buccal: one side of the direction of travel all along (away from the teeth's middle at
  // the path's middle), so the rings never flip.
  std::vector<Vec2> buccalDir(rings), tangent(rings);
  for (size_t k = 0; k < rings; ++k) {
    tangent[k] = Parabola::normalized2(path[std::min(k + 1, rings - 1)] - path[k > 0 ? k - 1 : 0]);
    buccalDir[k] = {-tangent[k].y, tangent[k].x};
  }
  const double side = dot(buccalDir[rings / 2], path[rings / 2] - middle) >= 0 ? 1.0 : -1.0;
  for (Vec2& b : buccalDir) b = b * side;
  // Curvature towards either side; an offset beyond the radius of curvature on the side of
  // its centre would fold, so each side reaches at most kInnerReach of the tightest radius
  // nearby (averaged where that is smaller: a smooth edge).
  constexpr size_t kSpan = 2, kWindow = 10;
  std::vector<double> towardsBuccal(rings, 0), towardsLingual(rings, 0);
  for (size_t k = kSpan; k + kSpan < rings; ++k) {
    const Vec2 a = tangent[k - kSpan], b = tangent[k + kSpan];
    const double kappa = side * std::atan2(cross(a, b), dot(a, b)) / (2 * kSpan * kPathStep);  // > 0: centre buccal
    towardsBuccal[k] = std::max(0.0, kappa);
    towardsLingual[k] = std::max(0.0, -kappa);
  }
  auto reachOf = [&](const std::vector<double>& curvature) {
    std::vector<double> tight(rings), reach(rings);
    for (size_t k = 0; k < rings; ++k) {
      double worst = 0;
      for (size_t q = k >= kWindow ? k - kWindow : 0; q < std::min(rings, k + kWindow + 1); ++q) worst = std::max(worst, curvature[q]);
      tight[k] = worst > 0 ? kInnerReach / worst : 1e3;
    }
    for (size_t k = 0; k < rings; ++k) {
      double sum = 0;
      size_t count = 0;
      for (size_t q = k >= kWindow ? k - kWindow : 0; q < std::min(rings, k + kWindow + 1); ++q) sum += tight[q], ++count;
      reach[k] = std::min(sum / static_cast<double>(count), tight[k]);
    }
    return reach;
  };
  const std::vector<double> buccalReach = reachOf(towardsBuccal), lingualReach = reachOf(towardsLingual);

  // Per tooth: the ring nearest it, its gum level (as height h = up·z) and its cervical reach.
  struct Station {
    double ring, h, buccal, lingual;
  };
  std::vector<Station> stations;
  for (const CrownTruth& c : cast.teeth) {
    size_t nearest = 0;
    for (size_t k = 1; k < rings; ++k)
      if (norm(path[k] - Vec2{c.centre.x, c.centre.y}) < norm(path[nearest] - Vec2{c.centre.x, c.centre.y})) nearest = k;
    const double h = dot(Vec3{0, 0, c.gumLevel}, up);
    double buccal = 0, lingual = 0;
    for (const Vec3& v : c.mesh.vertices) {
      if (dot(v, up) > h + 1.0) continue;
      const double a = dot(Vec2{v.x, v.y} - path[nearest], buccalDir[nearest]);
      buccal = std::max(buccal, a);
      lingual = std::max(lingual, -a);
    }
    stations.push_back({static_cast<double>(nearest), h, buccal + options.ridgeMargin, lingual + options.ridgeMargin});
  }
  auto at = [&](size_t k, double Station::*field) {
    const double x = static_cast<double>(k);
    if (x <= stations.front().ring) return stations.front().*field;
    for (size_t s = 0; s + 1 < stations.size(); ++s)
      if (x <= stations[s + 1].ring) {
        const double span = stations[s + 1].ring - stations[s].ring;
        const double f = span > 0 ? (x - stations[s].ring) / span : 0;
        return stations[s].*field * (1 - f) + stations[s + 1].*field * f;
      }
    return stations.back().*field;
  };
  double meanGum = 0, lowestGum = INFINITY;
  for (const Station& s : stations) meanGum += s.h, lowestGum = std::min(lowestGum, s.h);
  meanGum /= static_cast<double>(stations.size());
  const double face = std::min(meanGum - options.ridgeHeight, lowestGum - 0.2);  // base face, as h
  const double back = face - options.baseThickness;
  cast.baseFaceZ = cast.up * face;
  cast.baseBackZ = cast.up * back;

  // Ridge: chamfered trapezoid from 1 mm inside the base up to the gum levels.
  std::vector<std::vector<Vec2>> ridge(rings), base(rings);
  double widest = 0;
  struct RidgeRing {
    double top, bt, lt, bb, lb;
  };
  std::vector<RidgeRing> rr(rings);
  for (size_t k = 0; k < rings; ++k) {
    RidgeRing& r = rr[k];
    r.top = std::max(at(k, &Station::h), face + 0.2);
    r.bt = std::min(at(k, &Station::buccal), buccalReach[k]);
    r.lt = std::min(at(k, &Station::lingual), lingualReach[k]);
    r.bb = std::min(r.bt + kFlankSlope * (r.top - face + 1), buccalReach[k]);
    r.lb = std::min(r.lt + kFlankSlope * (r.top - face + 1), lingualReach[k]);
    widest = std::max(widest, r.bb + r.lb);
  }
  const int across = std::max(2, static_cast<int>(std::ceil((widest + 2 * options.baseMargin) / kProfileStep)));
  double baseBuccal = 0, baseLingual = 0;
  for (const RidgeRing& r : rr) baseBuccal = std::max(baseBuccal, r.bb), baseLingual = std::max(baseLingual, r.lb);
  baseBuccal += options.baseMargin;
  baseLingual += options.baseMargin;
  for (size_t k = 0; k < rings; ++k) {
    const RidgeRing& r = rr[k];
    const double u = cast.up;
    const double chamfer = std::min({0.8, 0.25 * (r.top - face + 1), 0.25 * (r.bt + r.lt)});
    std::vector<Vec2>& p = ridge[k];
    appendEdge(p, {-r.lb, u * (face - 1)}, {r.bb, u * (face - 1)}, across);
    p.push_back({r.bb, u * (face - 1)});
    p.push_back({r.bt, u * (r.top - chamfer)});
    appendEdge(p, {r.bt - chamfer, u * r.top}, {-r.lt + chamfer, u * r.top}, across);
    p.push_back({-r.lt + chamfer, u * r.top});
    p.push_back({-r.lt, u * (r.top - chamfer)});
    const double lingual = std::max(r.lb + 0.2, std::min(baseLingual, lingualReach[k]));
    const double buccal = std::max(r.bb + 0.2, std::min(baseBuccal, buccalReach[k]));
    std::vector<Vec2>& b = base[k];
    appendEdge(b, {-lingual, u * back}, {buccal, u * back}, across);
    appendEdge(b, {buccal, u * back}, {buccal, u * face}, 1);
    appendEdge(b, {buccal, u * face}, {-lingual, u * face}, across);
    appendEdge(b, {-lingual, u * face}, {-lingual, u * back}, 1);
  }
  cast.ridge = sweepProfile(path, buccalDir, ridge);
  cast.base = sweepProfile(path, buccalDir, base);
  return cast;
}

}  // namespace divitor::phantom
