#include "core/ortho/measurements.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include "core/error/error.h"
#include "core/ortho/cusp_plane.h"

namespace divitor::ortho {

namespace {

bool upperQuadrant(int q) { return q == 1 || q == 2; }
int rightQuadrant(batch::Arch a) { return a == batch::Arch::Maxillary ? 1 : 4; }
int leftQuadrant(batch::Arch a) { return a == batch::Arch::Maxillary ? 2 : 3; }
std::string toothName(int fdi) { return "tooth " + std::to_string(fdi); }

// Arch order: quadrant 1 (4) from its most distal tooth to the central incisor, then
// quadrant 2 (3) from the central incisor distally.
int archOrderKey(int fdi) { return (fdi / 10 == 1 || fdi / 10 == 4) ? -(fdi % 10) : fdi % 10; }

Vec3 inPlane(Vec3 v, Vec3 crown) { return v - crown * dot(v, crown); }

Measurement absent(std::string name, std::string arch, int fdi, std::string unit, std::string reason) {
  Measurement m{std::move(name), std::move(arch), fdi, std::move(unit), std::nullopt, std::move(reason), {}};
  return m;
}

void addToothValues(const ToothLandmarks& t, const std::string& arch, std::vector<Measurement>& out) {
  out.push_back({"mesiodistal-width", arch, t.fdi, "mm", t.mesiodistalWidth, "",
                 {{"mesial-contact", t.fdi, 0, t.mesialContact}, {"distal-contact", t.fdi, 0, t.distalContact}}});
  out.push_back({"vestibulolingual-width", arch, t.fdi, "mm", t.vestibulolingualWidth, "",
                 {{"buccal-point", t.fdi, 0, t.buccalPoint}, {"lingual-point", t.fdi, 0, t.lingualPoint}}});
  out.push_back({"crown-height", arch, t.fdi, "mm", t.crownHeight, "",
                 {{"cervical-point", t.fdi, 0, t.cervicalPoint}, {"highest-point", t.fdi, 0, t.highestPoint}}});
}

// A distance between one cusp landmark on each side (inter-canine, inter-molar widths).
Measurement crossArchWidth(const ArchMeasurements& a, const std::string& name, const std::string& arch, int position,
                           const std::string& landmarkName) {
  const int r = rightQuadrant(a.arch) * 10 + position, l = leftQuadrant(a.arch) * 10 + position;
  std::string missing;
  for (int fdi : {r, l}) {
    const ToothLandmarks* t = a.tooth(fdi);
    if (!t) missing += (missing.empty() ? "" : ", ") + toothName(fdi) + " missing";
    else if (!t->cuspTip) missing += (missing.empty() ? "" : ", ") + toothName(fdi) + ": no " + landmarkName + " found";
  }
  if (!missing.empty()) return absent(name, arch, 0, "mm", missing);
  const Vec3 pr = *a.tooth(r)->cuspTip, pl = *a.tooth(l)->cuspTip;
  return {name, arch, 0, "mm", norm(pr - pl), "", {{landmarkName, r, 0, pr}, {landmarkName, l, 0, pl}}};
}

// The contact polyline from the mesial contact of one first molar to the other's
// (README: arch length), in the occlusal plane.
Measurement archLength(const ArchMeasurements& a, const std::string& arch) {
  const int qr = rightQuadrant(a.arch), ql = leftQuadrant(a.arch);
  std::string missing;
  for (int fdi : {qr * 10 + 6, ql * 10 + 6})
    if (!a.tooth(fdi)) missing += (missing.empty() ? "" : ", ") + toothName(fdi) + " missing";
  if (!missing.empty()) return absent("arch-length", arch, 0, "mm", missing);

  std::vector<const ToothLandmarks*> chain;
  for (int p = 6; p >= 1; --p)
    if (const ToothLandmarks* t = a.tooth(qr * 10 + p)) chain.push_back(t);
  for (int p = 1; p <= 6; ++p)
    if (const ToothLandmarks* t = a.tooth(ql * 10 + p)) chain.push_back(t);
  // The side of a tooth facing the next one along the chain: towards the midline on the
  // right side (its mesial contact), then away from it (distal) on the left side.
  auto facingNext = [&](const ToothLandmarks* t) { return t->fdi / 10 == qr ? t->mesialContact : t->distalContact; };
  auto facingPrevious = [&](const ToothLandmarks* t) { return t->fdi / 10 == qr ? t->distalContact : t->mesialContact; };
  auto adjacent = [&](int f1, int f2) {
    if (f1 / 10 == f2 / 10) return std::abs(f1 % 10 - f2 % 10) == 1;
    return f1 % 10 == 1 && f2 % 10 == 1;
  };
  std::vector<Landmark> points;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    const ToothLandmarks *t = chain[i], *n = chain[i + 1];
    if (adjacent(t->fdi, n->fdi)) {
      points.push_back({"contact", t->fdi, n->fdi, (facingNext(t) + facingPrevious(n)) / 2.0});
    } else {  // a missing tooth's space: bridged straight from one neighbour to the other
      points.push_back({t->fdi / 10 == qr ? "mesial-contact" : "distal-contact", t->fdi, 0, facingNext(t)});
      points.push_back({n->fdi / 10 == qr ? "distal-contact" : "mesial-contact", n->fdi, 0, facingPrevious(n)});
    }
  }
  const Vec3 crown = a.axis.crown;
  double length = 0;
  for (size_t i = 0; i + 1 < points.size(); ++i) length += norm(inPlane(points[i + 1].position - points[i].position, crown));
  return {"arch-length", arch, 0, "mm", length, "", points};
}

Measurement boltonRatio(const std::string& name, const ArchMeasurements* upper, const ArchMeasurements* lower,
                        int lastPosition) {
  if (!upper || !lower)
    return absent(name, "both", 0, "%",
                  std::string("needs both arches: the ") + (!upper ? "maxillary" : "mandible") + " was not measured");
  std::string missing;
  std::vector<Landmark> landmarks;
  double sums[2] = {0, 0};
  const ArchMeasurements* arches[2] = {lower, upper};
  for (int k = 0; k < 2; ++k)
    for (int q : {rightQuadrant(arches[k]->arch), leftQuadrant(arches[k]->arch)})
      for (int p = 1; p <= lastPosition; ++p) {
        const int fdi = q * 10 + p;
        const ToothLandmarks* t = arches[k]->tooth(fdi);
        if (!t) {
          missing += (missing.empty() ? "" : ", ") + std::to_string(fdi);
          continue;
        }
        sums[k] += t->mesiodistalWidth;
        landmarks.push_back({"mesial-contact", fdi, 0, t->mesialContact});
        landmarks.push_back({"distal-contact", fdi, 0, t->distalContact});
      }
  if (!missing.empty()) return absent(name, "both", 0, "%", "teeth missing: " + missing);
  return {name, "both", 0, "%", 100.0 * sums[0] / sums[1], "", landmarks};
}

}  // namespace

const Measurement* ArchMeasurements::find(const std::string& name, int fdi) const {
  for (const Measurement& m : values)
    if (m.name == name && m.fdi == fdi) return &m;
  return nullptr;
}

const ToothLandmarks* ArchMeasurements::tooth(int fdi) const {
  for (const ToothLandmarks& t : teeth)
    if (t.fdi == fdi) return &t;
  return nullptr;
}

const Measurement* ExamMeasurements::find(const std::string& name, int fdi) const {
  for (const std::optional<ArchMeasurements>* a : {&maxillary, &mandible})
    if (*a)
      if (const Measurement* m = (*a)->find(name, fdi)) return m;
  for (const Measurement& m : bolton)
    if (m.name == name && m.fdi == fdi) return &m;
  return nullptr;
}

void checkToothMesh(const ToothMesh& tooth, batch::Arch arch, const std::string& where) {
  const int q = tooth.fdi / 10, p = tooth.fdi % 10;
  if (tooth.fdi < 11 || tooth.fdi > 48 || q < 1 || q > 4 || p < 1 || p > 8)
    throwBadInput(where, "FDI number " + std::to_string(tooth.fdi) + " is not a permanent tooth (11-18, 21-28, 31-38, 41-48)");
  if (upperQuadrant(q) != (arch == batch::Arch::Maxillary))
    throwBadInput(where, toothName(tooth.fdi) + " is a " + (upperQuadrant(q) ? "maxillary" : "mandibular") +
                             " tooth, but the arch is the " + batch::archName(arch));
  const Mesh& m = tooth.mesh;
  if (m.triangles.size() < 4) throwBadInput(where, toothName(tooth.fdi) + ": mesh has fewer than 4 triangles");
  for (const Triangle& t : m.triangles)
    for (uint32_t i : t)
      if (i >= m.vertices.size()) throwBadInput(where, toothName(tooth.fdi) + ": triangle index out of range");
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& v : m.vertices)
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(v[k])) throwBadInput(where, toothName(tooth.fdi) + ": non-finite vertex coordinate");
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  const double size = norm(hi - lo);
  if (size < 0.5 || size > 30)
    throwBadInput(where, toothName(tooth.fdi) + ": mesh is " + std::to_string(size) +
                             " mm across (bounding box diagonal), not one tooth crown (0.5..30 mm)");
}

ArchMeasurements measureArch(const std::vector<ToothMesh>& teeth, batch::Arch arch, const MeasureOptions& options) {
  if (arch == batch::Arch::Both) throwBadInput(options.where, "measure one arch at a time (maxillary or mandible)");
  if (teeth.empty()) throwBadInput(options.where, std::string("no teeth to measure in the ") + batch::archName(arch));
  std::set<int> seen;
  for (const ToothMesh& t : teeth) {
    checkToothMesh(t, arch, options.where);
    if (!seen.insert(t.fdi).second) throwBadInput(options.where, toothName(t.fdi) + " given twice");
  }
  std::vector<const ToothMesh*> ordered;
  for (const ToothMesh& t : teeth) ordered.push_back(&t);
  std::sort(ordered.begin(), ordered.end(),
            [](const ToothMesh* a, const ToothMesh* b) { return archOrderKey(a->fdi) < archOrderKey(b->fdi); });

  ArchMeasurements out;
  out.arch = arch;
  out.axis = fitOcclusalAxis(teeth, options.occlusalAxis);
  if (!options.occlusalAxis) {
    // The gum-line axis starts the cusp plane's fit (its sign is the crowns' side).
    std::optional<CuspPlane> cusps = fitCuspPlane(teeth, out.axis.crown);
    if (!cusps) {
      out.axis.source += " (the cusp tips span no plane)";
    } else if (options.frame == MeasureFrame::CuspTips) {
      out.alternative = out.axis;
      out.axis = cusps->axis;
    } else {
      out.alternative = cusps->axis;
    }
    if (out.alternative)
      out.alternativeLeanDeg =
          std::acos(std::clamp(dot(out.axis.crown, out.alternative->crown), -1.0, 1.0)) * 180 / std::numbers::pi;
  }
  std::vector<int> fdis;
  std::vector<const Mesh*> meshes;
  for (const ToothMesh* t : ordered) {
    fdis.push_back(t->fdi);
    meshes.push_back(&t->mesh);
  }
  const std::vector<ToothDirections> dirs = refinedArchDirections(meshes, fdis, out.axis.crown);
  for (size_t i = 0; i < ordered.size(); ++i) out.teeth.push_back(toothLandmarks(ordered[i]->fdi, ordered[i]->mesh, dirs[i]));
  const std::string archName = batch::archName(arch);
  for (const ToothLandmarks& t : out.teeth) addToothValues(t, archName, out.values);
  out.values.push_back(crossArchWidth(out, "inter-canine-width", archName, 3, "canine-cusp-tip"));
  out.values.push_back(crossArchWidth(out, "inter-molar-width", archName, 6, "mesiobuccal-cusp-tip"));
  out.values.push_back(archLength(out, archName));
  return out;
}

ExamMeasurements measureExam(std::optional<ArchMeasurements> maxillary, std::optional<ArchMeasurements> mandible) {
  if (maxillary && maxillary->arch != batch::Arch::Maxillary)
    throwBadInput("measurements", "the maxillary measurements are of another arch");
  if (mandible && mandible->arch != batch::Arch::Mandible)
    throwBadInput("measurements", "the mandible measurements are of another arch");
  ExamMeasurements e;
  e.maxillary = std::move(maxillary);
  e.mandible = std::move(mandible);
  const ArchMeasurements* up = e.maxillary ? &*e.maxillary : nullptr;
  const ArchMeasurements* low = e.mandible ? &*e.mandible : nullptr;
  e.bolton.push_back(boltonRatio("bolton-overall", up, low, 6));
  e.bolton.push_back(boltonRatio("bolton-anterior", up, low, 3));
  return e;
}

}  // namespace divitor::ortho
