#include "core/ortho/occlusal_frame.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error/error.h"
#include "core/geometry/polynomial_fit.h"
#include "core/geometry/plane_fit.h"
#include "core/ortho/tooth_landmarks.h"

namespace divitor::ortho {

namespace {

// Cervical faces: triangles facing away from the crown by less than this angle.
constexpr double kCervicalMaxTiltDeg = 35;
// ... and lying within this distance of the tooth's lowest point along the axis.
constexpr double kCervicalBand = 1.5;
constexpr int kMaxPasses = 8;

struct TriangleGeometry {
  Vec3 centroid, areaNormal;  // areaNormal: outward normal times area
};

TriangleGeometry triangleGeometry(const Mesh& m, const Triangle& t) {
  const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
  return {(a + b + c) / 3.0, cross(b - a, c - a) * 0.5};
}

// Eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix, and the two largest
// eigenvalues.
struct SmallestAxis {
  Vec3 vector;
  double largest = 0, middle = 0;
};

SmallestAxis smallestEigenvector(const std::array<std::array<double, 3>, 3>& a) {
  const SymmetricEigen e = symmetricEigen(a);
  return {e.vectors[0], e.values[2], e.values[1]};
}

struct CervicalCut {
  Vec3 centroid, areaNormal;
  double area = 0;
};

// One tooth's triangles, computed once for all the fitting passes.
struct ToothFaces {
  std::vector<TriangleGeometry> faces;
  std::vector<double> areas;
  const Mesh* mesh = nullptr;
};

ToothFaces toothFaces(const Mesh& m) {
  ToothFaces f;
  f.mesh = &m;
  f.faces.reserve(m.triangles.size());
  for (const Triangle& t : m.triangles) {
    f.faces.push_back(triangleGeometry(m, t));
    f.areas.push_back(norm(f.faces.back().areaNormal));
  }
  return f;
}

// The faces of one tooth's mesh facing away from the crown near its lowest point.
CervicalCut cervicalCut(const ToothFaces& f, Vec3 crown) {
  double lowest = std::numeric_limits<double>::max();
  for (const Vec3& p : f.mesh->vertices) lowest = std::min(lowest, dot(p, crown));
  const double cosMax = std::cos(kCervicalMaxTiltDeg * 3.14159265358979323846 / 180);
  CervicalCut cut;
  Vec3 weighted{};
  for (size_t i = 0; i < f.faces.size(); ++i) {
    const TriangleGeometry& g = f.faces[i];
    const double a = f.areas[i];
    if (a <= 0 || dot(g.areaNormal, crown) > -cosMax * a) continue;
    if (dot(g.centroid, crown) > lowest + kCervicalBand) continue;
    weighted += g.centroid * a;
    cut.areaNormal += g.areaNormal;
    cut.area += a;
  }
  if (cut.area > 0) cut.centroid = weighted / cut.area;
  return cut;
}

// One fitting pass: the new axis from the cervical cuts seen along `crown`.
std::optional<Vec3> refitAxis(const std::vector<ToothFaces>& teeth, Vec3 crown, bool& byPlane) {
  std::vector<CervicalCut> cuts;
  Vec3 normalSum{};
  for (const ToothFaces& t : teeth) {
    const CervicalCut c = cervicalCut(t, crown);
    if (c.area <= 0) continue;
    cuts.push_back(c);
    normalSum += c.areaNormal;
  }
  if (cuts.empty()) return std::nullopt;
  if (cuts.size() >= 3) {
    Vec3 mean{};
    for (const CervicalCut& c : cuts) mean += c.centroid;
    mean = mean / static_cast<double>(cuts.size());
    std::array<std::array<double, 3>, 3> cov{};
    for (const CervicalCut& c : cuts) {
      const Vec3 d = c.centroid - mean;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) cov[static_cast<size_t>(i)][static_cast<size_t>(j)] += d[i] * d[j];
    }
    const SmallestAxis axis = smallestEigenvector(cov);
    const double n = static_cast<double>(cuts.size());
    // The centres must span the plane (at least 2 mm in both directions), not a line.
    if (axis.middle / n > 4.0) {
      byPlane = true;
      const Vec3 v = normalized(axis.vector);
      return dot(v, crown) >= 0 ? v : -v;
    }
  }
  byPlane = false;
  return normalized(-normalSum);
}

}  // namespace

Vec3 surfaceCentroid(const Mesh& m) {
  Vec3 sum{};
  double area = 0;
  for (const Triangle& t : m.triangles) {
    const TriangleGeometry g = triangleGeometry(m, t);
    const double a = norm(g.areaNormal);
    sum += g.centroid * a;
    area += a;
  }
  return area > 0 ? sum / area : m.vertices.front();
}

Vec3 crownSide(const std::vector<ToothMesh>& teeth, Vec3 axis) {
  axis = normalized(axis);
  double balance = 0;
  for (const ToothMesh& t : teeth) {
    if (t.mesh.vertices.empty()) continue;
    const double c = dot(surfaceCentroid(t.mesh), axis);
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const Vec3& p : t.mesh.vertices) {
      lo = std::min(lo, dot(p, axis));
      hi = std::max(hi, dot(p, axis));
    }
    balance += (hi - c) - (c - lo);
  }
  return balance >= 0 ? axis : -axis;
}

OcclusalAxis fitOcclusalAxis(const std::vector<ToothMesh>& teeth, std::optional<Vec3> given) {
  OcclusalAxis out;
  if (given) {
    if (!(norm(*given) > 0) || !std::isfinite(norm(*given))) throwBadInput("occlusal axis", "must be a finite non-zero vector");
    out.crown = crownSide(teeth, *given);
    out.source = "given";
    return out;
  }
  Vec3 crown = crownSide(teeth, {0, 0, 1});
  std::vector<ToothFaces> faces;
  for (const ToothMesh& t : teeth) faces.push_back(toothFaces(t.mesh));
  bool byPlane = false;
  for (int pass = 1; pass <= kMaxPasses; ++pass) {
    const std::optional<Vec3> next = refitAxis(faces, crown, byPlane);
    out.iterations = pass;
    if (!next) break;
    const double change = norm(*next - crown);
    crown = *next;
    if (change < 1e-7) break;
  }
  out.crown = crown;
  out.source = byPlane ? "fitted to the cervical cuts" : "fitted to the cervical faces' normals";
  return out;
}

namespace {

bool rightSide(int fdi) { return fdi / 10 == 1 || fdi / 10 == 4; }

Vec3 inPlane(Vec3 v, Vec3 crown) { return v - crown * dot(v, crown); }

}  // namespace

std::vector<ToothDirections> archDirections(const std::vector<Vec3>& centres, const std::vector<int>& fdis, Vec3 crown) {
  // u: across the arch, from the right side's teeth to the left side's (else patient +x).
  Vec3 right{}, left{};
  int nr = 0, nl = 0;
  for (size_t i = 0; i < centres.size(); ++i) (rightSide(fdis[i]) ? (++nr, right += centres[i]) : (++nl, left += centres[i]));
  Vec3 across{};
  if (nr > 0 && nl > 0) across = inPlane(left / nl - right / nr, crown);
  if (norm(across) < 1.0) across = inPlane({1, 0, 0}, crown);
  if (norm(across) < 1e-6) across = inPlane({0, 1, 0}, crown);
  across = normalized(across);
  const Vec3 depth = normalized(cross(crown, across));

  std::vector<double> u, w;
  double mean = 0;
  for (const Vec3& c : centres) mean += dot(c, across);
  mean /= static_cast<double>(centres.size());
  constexpr double kScale = 20;  // mm: keeps the normal equations well conditioned
  for (const Vec3& c : centres) {
    u.push_back((dot(c, across) - mean) / kScale);
    w.push_back(dot(c, depth) / kScale);
  }
  std::vector<double> coef;
  for (int degree = std::min<int>(4, static_cast<int>(centres.size()) - 1); degree >= 1 && coef.empty(); --degree)
    coef = fitPolynomial(u, w, degree);

  // The side the curve opens to, from its mean curvature; posterior (+y) when straight.
  double curvature = 0;
  for (double x : u) curvature += coef.empty() ? 0 : polynomialDerivative(coef, x, 2);
  Vec3 opens = curvature > 1e-3 * static_cast<double>(u.size()) ? depth
               : curvature < -1e-3 * static_cast<double>(u.size()) ? -depth
                                                                   : normalized(inPlane({0, 1, 0}, crown));
  std::vector<ToothDirections> out;
  for (size_t i = 0; i < centres.size(); ++i) {
    const double slope = coef.empty() ? 0 : polynomialDerivative(coef, u[i], 1);
    Vec3 tangent = normalized(across + depth * slope);
    const Vec3 distal = rightSide(fdis[i]) ? -tangent : tangent;
    Vec3 buccal = normalized(cross(crown, distal));
    if (dot(buccal, opens) > 0) buccal = -buccal;
    out.push_back({distal, buccal, crown});
  }
  return out;
}

std::vector<ToothDirections> refinedArchDirections(const std::vector<const Mesh*>& meshes, const std::vector<int>& fdis,
                                                   Vec3 crown) {
  constexpr int kCentreRefinements = 2;
  std::vector<Vec3> centres;
  for (const Mesh* m : meshes) centres.push_back(surfaceCentroid(*m));
  for (int pass = 0; pass < kCentreRefinements; ++pass) {
    const std::vector<ToothDirections> dirs = archDirections(centres, fdis, crown);
    for (size_t i = 0; i < meshes.size(); ++i) centres[i] = footprintCentre(*meshes[i], dirs[i]);
  }
  return archDirections(centres, fdis, crown);
}

}  // namespace divitor::ortho
