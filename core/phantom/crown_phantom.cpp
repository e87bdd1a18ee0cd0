#include "core/phantom/crown_phantom.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error/error.h"
#include "core/phantom/phantom_writer.h"
#include "core/phantom/true_surface.h"

namespace divitor::phantom {

namespace {

using nlohmann::json;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void requireRange(bool ok, const std::string& option, double value, const std::string& range) {
  if (!ok) throwUsage("option --" + option + ": " + text(value) + " is out of range (" + range + ")");
}

Box3 boundsOf(const CrownCast& cast, const RigidTransform& t) {
  Box3 b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const Mesh* m : cast.solids())
    for (const Vec3& v : m->vertices) {
      const Vec3 q = t.apply(v);
      b.extend({q, q});
    }
  return b;
}

const char* typeName(int fdi) {
  static const char* names[] = {"tooth", "central-incisor", "lateral-incisor", "canine", "first-premolar",
                                "second-premolar", "first-molar", "second-molar", "third-molar"};
  return names[fdi % 10];
}

json vec(Vec3 v) { return json::array({v.x, v.y, v.z}); }
json matrix(const RigidTransform& t) {
  const auto m = t.matrix();
  json rows = json::array();
  for (size_t r = 0; r < 4; ++r) rows.push_back(json::array({m[4 * r], m[4 * r + 1], m[4 * r + 2], m[4 * r + 3]}));
  return rows;
}

json toothJson(const CrownTruth& t, const RigidTransform& P) {
  Box3 box{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const Vec3& v : t.visible.vertices) {
    const Vec3 q = P.apply(v);
    box.extend({q, q});
  }
  json j{{"fdi", t.fdi},
         {"type", typeName(t.fdi)},
         {"file", t.file},
         {"mesiodistalWidth", t.mesiodistal},
         {"vestibulolingualWidth", t.vestibulolingual},
         {"crownHeight", t.crownHeight},
         {"centre", vec(P.apply(t.centre))},
         {"centreOcclusal", vec(t.centre)},
         {"mesialContact", vec(P.apply(t.mesialContact))},
         {"distalContact", vec(P.apply(t.distalContact))},
         {"buccalPoint", vec(P.apply(t.buccalPoint))},
         {"lingualPoint", vec(P.apply(t.lingualPoint))},
         {"tip", vec(P.apply(t.highestPoint))},
         {"cuspTipOfOcclusalPlane", vec(P.apply(t.cuspTip))},
         {"cervicalPoint", vec(P.apply(t.cervicalPoint))},
         {"gumLevelOcclusal", t.gumLevel},
         {"visibleBox", {{"lo", vec(box.lo)}, {"hi", vec(box.hi)}}},
         {"distalDirection", vec(P.applyToVector(t.distal))},
         {"buccalDirection", vec(P.applyToVector(t.buccal))},
         {"crownDirection", vec(P.applyToVector(t.crown))}};
  if (t.mesiobuccalCuspTip) j["mesiobuccalCuspTip"] = vec(P.apply(*t.mesiobuccalCuspTip));
  if (t.buccalCuspTip) j["buccalCuspTip"] = vec(P.apply(*t.buccalCuspTip));
  return j;
}

json castJson(const PlacedCrownCast& pc, const std::map<Jaw, std::string>& files, const std::map<Jaw, size_t>& points) {
  const CrownCast& c = pc.cast;
  const RigidTransform& P = pc.toPatient;
  json teeth = json::array();
  for (const CrownTruth& t : c.teeth) teeth.push_back(toothJson(t, P));
  const bool upper = c.jaw == Jaw::Maxillary;
  json landmarks = json::object();
  const CrownTruth *cr = c.tooth(upper ? 13 : 43), *cl = c.tooth(upper ? 23 : 33);
  if (cr && cl) {
    landmarks["canineCuspTips"] = {{std::to_string(cr->fdi), vec(P.apply(cr->highestPoint))},
                                   {std::to_string(cl->fdi), vec(P.apply(cl->highestPoint))}};
    landmarks["interCanineWidth"] = norm(cr->highestPoint - cl->highestPoint);
  }
  const CrownTruth *mr = c.tooth(upper ? 16 : 46), *ml = c.tooth(upper ? 26 : 36);
  if (mr && ml) {
    landmarks["mesiobuccalCuspTips"] = {{std::to_string(mr->fdi), vec(P.apply(*mr->mesiobuccalCuspTip))},
                                        {std::to_string(ml->fdi), vec(P.apply(*ml->mesiobuccalCuspTip))}};
    landmarks["interMolarWidth"] = norm(*mr->mesiobuccalCuspTip - *ml->mesiobuccalCuspTip);
  }
  const CrownCastOptions& o = c.options;
  json j{{"jaw", jawName(c.jaw)},
         {"occlusalToPatient", matrix(P)},
         {"meshToOcclusal", matrix(c.meshToOcclusal)},
         {"arch",
          {{"model", "real crowns on an alveolar ridge and a horseshoe base"},
           {"baseZOcclusal", json::array({std::min(c.baseFaceZ, c.baseBackZ), std::max(c.baseFaceZ, c.baseBackZ)})},
           {"faceZOcclusal", c.baseFaceZ},
           {"baseThickness", o.baseThickness},
           {"ridgeHeight", o.ridgeHeight},
           {"sink", o.sink},
           {"ridgeMargin", o.ridgeMargin},
           {"baseMargin", o.baseMargin},
           {"centreLineLength", c.archLengthOfPath},
           {"crownDirectionOcclusal", c.up}}},
         {"occlusalPlane",
          {{"method", "least squares z = a*x + b*y + c through one cusp tip per tooth (incisors, canines: summit; "
                      "premolars: buccal cusp tip; molars: mesiobuccal cusp tip), refitted until it settles; then "
                      "levelled to z = 0 of the occlusal frame"},
           {"normalInCrownFiles", vec(c.plane.normalInMesh)},
           {"leanFromCrownFilesAxisDeg", c.plane.leanFromMeshAxisDeg},
           {"rmsResidual", c.plane.rmsResidual},
           {"maxResidual", c.plane.maxResidual},
           {"iterations", c.plane.iterations},
           {"gumPlaneLeanDeg", c.plane.gumPlaneLeanDeg}}},
         {"teeth", teeth},
         {"landmarks", landmarks},
         {"referenceMark", nullptr},
         {"bubbles", json::array()}};
  if (auto it = files.find(c.jaw); it != files.end()) j["trueSurface"] = it->second;
  if (auto it = points.find(c.jaw); it != points.end()) j["trueSurfacePoints"] = it->second;
  return j;
}

double sumWidths(const CrownCast& c, std::initializer_list<int> positions, bool& complete) {
  double s = 0;
  const int q1 = c.jaw == Jaw::Maxillary ? 1 : 4, q2 = c.jaw == Jaw::Maxillary ? 2 : 3;
  for (int p : positions)
    for (int q : {q1, q2}) {
      const CrownTruth* t = c.tooth(q * 10 + p);
      if (t) s += t->mesiodistal;
      else complete = false;
    }
  return s;
}

}  // namespace

void CrownPhantomRequest::validate() const {
  cast.validate();
  requireRange(size >= 64 && size <= 1024, "size", size, "64..1024");
  requireRange(pixelSpacing > 0 && pixelSpacing <= 2, "pixel-spacing", pixelSpacing, "0 < MM <= 2");
  requireRange(sliceSpacing >= 0 && sliceSpacing <= 3, "slice-spacing", sliceSpacing, "0 < MM <= 3");
  requireRange(slices >= 0 && slices <= 2000, "slices", slices, "1..2000");
  requireRange(std::fabs(tiltX) <= 10, "tilt-x", tiltX, "-10..10 degrees");
  requireRange(std::fabs(tiltY) <= 10, "tilt-y", tiltY, "-10..10 degrees");
  requireRange(std::fabs(shiftX) <= 50, "shift-x", shiftX, "-50..50 mm");
  requireRange(std::fabs(shiftY) <= 50, "shift-y", shiftY, "-50..50 mm");
  requireRange(gap >= 2 && gap <= 100, "gap", gap, "2..100 mm");
  requireRange(noiseSigma >= 0 && noiseSigma <= 500, "noise", noiseSigma, "0..500 HU");
  requireRange(blurSigma >= 0 && blurSigma <= 2, "blur", blurSigma, "0..2 mm");
  requireRange(rays >= 1 && rays <= 256, "rays", rays, "1..256");
  requireRange(surfaceSpacing >= 0.02 && surfaceSpacing <= 2, "surface-spacing", surfaceSpacing, "0.02..2 mm");
}

std::string CrownPhantomRequest::canonical() const {
  std::ostringstream s;
  s << "crowns=" << crowns.filename().string() << ";pair=" << pair << ";jaw=" << jawName(jaw) << ";size=" << size
    << ";spacing=" << text(pixelSpacing) << "," << text(effectiveSliceSpacing()) << ";slices=" << slices
    << ";tilt=" << text(tiltX) << "," << text(tiltY) << ";shift=" << text(shiftX) << "," << text(shiftY)
    << ";gap=" << text(gap) << ";base=" << text(cast.baseThickness) << ";ridge=" << text(cast.ridgeHeight)
    << ";sink=" << text(cast.sink) << ";blur=" << text(blurSigma) << ";rays=" << rays;
  return s.str();
}

CrownExam layoutCrownExam(const CrownPhantomRequest& request) {
  request.validate();
  CrownExam exam;
  exam.request = request;
  exam.tilt = RigidTransform::tilt(request.tiltX, request.tiltY);
  const std::vector<CrownFile> files = findCrownFiles(request.crowns);
  std::vector<Jaw> jaws = request.pair ? std::vector<Jaw>{Jaw::Maxillary, Jaw::Mandible} : std::vector<Jaw>{request.jaw};
  Box3 all{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  std::vector<Vec3> offsets;
  for (Jaw jaw : jaws) {
    PlacedCrownCast pc;
    pc.cast = buildCrownCast(files, jaw, request.cast);
    pc.folder = jawName(jaw);
    const Vec3 d{0, 0, jaw == Jaw::Mandible && request.pair ? -request.gap : 0};
    all.extend(boundsOf(pc.cast, RigidTransform::translationBy(d)));
    offsets.push_back(d);
    exam.casts.push_back(std::move(pc));
  }
  if (request.pair) {
    const double upperLow = exam.casts[0].cast.bounds().lo.z, lowerHigh = exam.casts[1].cast.bounds().hi.z - request.gap;
    if (upperLow - lowerHigh < 1.0)
      throwUsage("option --gap: " + text(request.gap) + " mm leaves the crowns of the two casts " +
                 text(upperLow - lowerHigh) + " mm apart (at least 1 mm): use --gap " +
                 text(std::ceil(request.gap + 1.0 - (upperLow - lowerHigh))) + " or more");
  }
  exam.boxCentre = (all.lo + all.hi) * 0.5;
  const std::string canon = request.canonical();
  const double h = request.pixelSpacing, s = request.effectiveSliceSpacing();
  const int n = request.size;
  const double half = (n - 1) * h / 2;
  int number = 1;
  for (size_t i = 0; i < exam.casts.size(); ++i) {
    PlacedCrownCast& pc = exam.casts[i];
    pc.toPatient = RigidTransform::translationBy({request.shiftX, request.shiftY, kTableZ}) * exam.tilt *
                   RigidTransform::translationBy(offsets[i] - exam.boxCentre);
    const Box3 b = boundsOf(pc.cast, pc.toPatient);
    if (b.lo.x < -half || b.hi.x > half || b.lo.y < -half || b.hi.y > half)
      throwUsage("the " + pc.folder + " cast (" + text(b.hi.x - b.lo.x) + " x " + text(b.hi.y - b.lo.y) +
                 " mm) does not fit the " + text(2 * half) + " mm field of view: use a larger --pixel-spacing or --size");
    const int needed = static_cast<int>(std::ceil((b.hi.z - b.lo.z + 2.0) / s)) + 1;
    const int slices = request.slices > 0 ? request.slices : needed;
    pc.coversCast = slices >= static_cast<int>(std::ceil((b.hi.z - b.lo.z) / s)) + 1;
    const double zCentre = (b.lo.z + b.hi.z) / 2;
    pc.grid.size = {n, n, slices};
    pc.grid.pixelSpacing = h;
    pc.grid.sliceSpacing = s;
    pc.grid.origin = {-half, -half, std::round((zCentre - (slices - 1) * s / 2) / s) * s};
    pc.seriesUid = phantomUid(request.seed, canon, "series:" + pc.folder);
    pc.number = number++;
  }
  exam.studyUid = phantomUid(request.seed, canon, "study");
  exam.frameOfReferenceUid = phantomUid(request.seed, canon, "frame-of-reference");
  exam.patientId = "PHANTOM-CROWNS-" + std::to_string(request.seed);
  exam.accessionNumber = "PC" + std::to_string(request.seed % 100000000000000ULL);
  return exam;
}

std::vector<SurfacePoint> crownCastSurface(const CrownCast& cast, double step) {
  const std::vector<const Mesh*> solids = cast.solids();
  const Box3 b = cast.bounds();
  constexpr double kCell = 0.5;
  const std::array<int, 2> cells{static_cast<int>(std::ceil((b.hi.x - b.lo.x) / kCell)) + 2,
                                 static_cast<int>(std::ceil((b.hi.y - b.lo.y) / kCell)) + 2};
  const ZRayCaster caster(solids, {b.lo.x - kCell, b.lo.y - kCell}, kCell, cells);
  std::vector<SurfacePoint> out;
  std::vector<ZRayCaster::Crossing> crossings;
  std::vector<int> winding(solids.size());
  for (uint32_t s = 0; s < solids.size(); ++s) {
    const Mesh& m = *solids[s];
    for (const Triangle& t : m.triangles) {
      const Vec3 a = m.vertices[t[0]], e1 = m.vertices[t[1]] - a, e2 = m.vertices[t[2]] - a;
      const Vec3 normal = normalized(cross(e1, e2));
      // About area / step² points, evenly: a rank-1 lattice of the unit square folded onto the triangle.
      const double area = norm(cross(e1, e2)) / 2;
      const int n = std::max(1, static_cast<int>(std::lround(area / (step * step))));
      int g = std::max(1, static_cast<int>(std::lround(n * 0.6180339887)));
      while (std::gcd(g, n) != 1) ++g;
      for (int i = 0; i < n; ++i) {
        double u = (i + 0.5) / n, v = ((i * g) % n + 0.5) / n;
        if (u + v > 1) u = 1 - u, v = 1 - v;
        if (n == 1) u = v = 1.0 / 3;
        const Vec3 p = a + e1 * u + e2 * v;
        crossings.clear();
        caster.cast(p.x, p.y, crossings);
        std::fill(winding.begin(), winding.end(), 0);
        for (const auto& c : crossings)
          if (c.z < p.z) winding[c.solid] += c.entering;
        bool covered = false;
        for (uint32_t o = 0; o < solids.size() && !covered; ++o) covered = o != s && winding[o] > 0;
        if (!covered) out.push_back({p, normal});
      }
    }
  }
  return out;
}

std::string crownGroundTruthJson(const CrownExam& exam, const std::map<Jaw, std::string>& surfaceFiles,
                                 const std::map<Jaw, size_t>& surfacePoints) {
  const CrownPhantomRequest& r = exam.request;
  const HuValues hu;
  json series = json::array();
  for (const PlacedCrownCast& pc : exam.casts)
    series.push_back({{"folder", pc.folder},
                      {"description", pc.cast.jaw == Jaw::Maxillary ? "Maxillary" : "Mandible"},
                      {"arch", pc.folder},
                      {"casts", json::array({pc.folder})},
                      {"seriesInstanceUid", pc.seriesUid},
                      {"seriesNumber", pc.number},
                      {"size", json::array({pc.grid.size[0], pc.grid.size[1], pc.grid.size[2]})},
                      {"spacing", json::array({pc.grid.pixelSpacing, pc.grid.pixelSpacing, pc.grid.sliceSpacing})},
                      {"origin", vec(pc.grid.origin)},
                      {"rowDirection", json::array({1, 0, 0})},
                      {"columnDirection", json::array({0, 1, 0})},
                      {"sliceDirection", json::array({0, 0, 1})},
                      {"coversCasts", pc.coversCast},
                      {"encoding", r.acrNema ? "acr-nema" : dicom::writeSyntaxName(r.syntax)},
                      {"transferSyntaxUid",
                       dicom::writeSyntaxUid(r.acrNema ? dicom::WriteSyntax::ImplicitLittle : r.syntax)}});
  json casts = json::array();
  for (const PlacedCrownCast& pc : exam.casts) casts.push_back(castJson(pc, surfaceFiles, surfacePoints));
  json root{
      {"format", "divitor-phantom-ground-truth"},
      {"version", 1},
      {"model", "real-crowns"},
      {"crowns", r.crowns.filename().string()},
      {"seed", r.seed},
      {"mode", r.pair ? "pair" : "single-jaw"},
      {"units", "mm, degrees, HU"},
      {"frames",
       {{"patient", "DICOM LPS of the written series; all positions unless the key ends in Occlusal"},
        {"occlusal", "per cast: x patient left, y posterior, z superior; the plane fitted through the cusp tips is "
                     "z = 0 (occlusalPlane)"},
        {"crownFiles", "the crowns' files: +y superior, x patient left, +z anterior; meshToOcclusal maps them to O"},
        {"occlusalToPatient", "p_patient = Rt*(p_occlusal + d - boxCentreOcclusal) + (shiftX, shiftY, tableZ); d = "
                              "(0, 0, -gap) for the mandible of a pair, else 0"},
        {"matrices", "4x4 row-major, acting on column vectors (x, y, z, 1)"}}},
      {"placement",
       {{"tiltXDeg", r.tiltX},
        {"tiltYDeg", r.tiltY},
        {"shift", json::array({r.shiftX, r.shiftY})},
        {"gap", r.pair ? r.gap : 0.0},
        {"tableZ", kTableZ},
        {"boxCentreOcclusal", vec(exam.boxCentre)}}},
      {"hu",
       {{"air", hu.air},
        {"plaster", hu.plaster},
        {"threshold", hu.threshold()},
        {"noiseSigma", r.noiseSigma},
        {"blurSigma", r.blurSigma},
        {"raysPerVoxel", r.rays},
        {"rescaleSlope", 1},
        {"rescaleIntercept", -1024},
        {"bitsStored", 12},
        {"range", json::array({-1024, 3071})}}},
      {"trueSurfaceSpacing", r.surfaceSpacing},
      {"trueSurfaceIncludesBubbles", false},
      {"trueSurfaceIncludesNeedles", false},
      {"patientId", exam.patientId},
      {"accessionNumber", exam.accessionNumber},
      {"studyInstanceUid", exam.studyUid},
      {"frameOfReferenceUid", exam.frameOfReferenceUid},
      {"series", series},
      {"casts", casts}};
  if (exam.casts.size() == 2) {
    bool complete = true;
    const CrownCast &up = exam.casts[0].cast, &low = exam.casts[1].cast;
    const double overall = sumWidths(low, {1, 2, 3, 4, 5, 6}, complete) / sumWidths(up, {1, 2, 3, 4, 5, 6}, complete);
    const double anterior = sumWidths(low, {1, 2, 3}, complete) / sumWidths(up, {1, 2, 3}, complete);
    if (complete)
      root["occlusion"] = {{"note", "the arches of a crowns folder are not in occlusion: no occlusion transform"},
                           {"boltonOverallPercent", 100 * overall},
                           {"boltonAnteriorPercent", 100 * anterior}};
  }
  return root.dump(2) + "\n";
}

CrownPhantomReport writeCrownPhantom(const CrownPhantomRequest& request) {
  CrownPhantomReport report;
  auto t0 = std::chrono::steady_clock::now();
  const CrownExam exam = layoutCrownExam(request);
  report.buildSeconds = secondsSince(t0);

  const dicom::WriteOptions writeOptions =
      prepareSeriesOutput(request.out, request.syntax, request.acrNema, exam.frameOfReferenceUid);
  std::error_code ec;

  // The analytic phantom's header rules, fed with this exam's identity.
  ExamLayout identity;
  identity.options.seed = request.seed;
  identity.studyUid = exam.studyUid;
  identity.frameOfReferenceUid = exam.frameOfReferenceUid;
  identity.patientId = exam.patientId;
  identity.accessionNumber = exam.accessionNumber;
  const std::string canon = request.canonical();

  MeshVoxeliseOptions vox;
  vox.rays = request.rays;
  vox.blurSigma = request.blurSigma;
  vox.noiseSigma = request.noiseSigma;
  vox.seed = request.seed;
  vox.threads = request.threads;
  std::map<Jaw, std::string> surfaceFiles;
  std::map<Jaw, size_t> surfacePoints;
  for (const PlacedCrownCast& pc : exam.casts) {
    const auto folder = request.out / pc.folder;
    std::filesystem::create_directories(folder, ec);
    if (ec) throwIo(folder.string(), "cannot create the series folder: " + ec.message());
    if (!pc.coversCast)
      report.warnings.push_back("short-stack: " + std::to_string(pc.grid.size[2]) + " slices do not cover the " +
                                pc.folder + " cast");
    t0 = std::chrono::steady_clock::now();
    std::vector<Mesh> placed;
    for (const Mesh* m : pc.cast.solids()) {
      placed.push_back(*m);
      for (Vec3& v : placed.back().vertices) v = pc.toPatient.apply(v);
    }
    std::vector<const Mesh*> solids;
    for (const Mesh& m : placed) solids.push_back(&m);
    vox.noiseLabel = pc.folder;
    size_t unbalanced = 0;
    const Volume volume = voxeliseMeshes(pc.grid, solids, vox, &unbalanced);
    report.unbalancedRays += unbalanced;
    report.voxeliseSeconds += secondsSince(t0);

    t0 = std::chrono::steady_clock::now();
    SeriesPlan plan{pc.folder, pc.cast.jaw == Jaw::Maxillary ? "Maxillary" : "Mandible", pc.folder, {pc.cast.jaw},
                    pc.number, {}, pc.coversCast, pc.seriesUid};
    plan.grid.size = pc.grid.size;
    plan.grid.spacing = pc.grid.pixelSpacing;
    plan.grid.origin = pc.grid.origin;
    dicom::GenericHeader header = seriesHeader(identity, plan);
    header.patient.name = "PHANTOM^CROWNS";
    header.study.description = "DIVITOR phantom plaster, real crowns";
    header.equipment.model = "real crowns v1";
    writeSeriesSlices(
        folder, header,
        [&](int k) {
          dicom::InstanceHeader in = sliceHeader(identity, plan, k);
          in.sopInstanceUid = phantomUid(request.seed, canon, "instance:" + pc.folder + ":" + std::to_string(k));
          const Vec3 p = pc.grid.at(0, 0, k);
          in.position = p;
          in.sliceLocation = p.z;
          in.sliceThickness = pc.grid.sliceSpacing;
          return in;
        },
        volume, writeOptions, request.threads);
    report.writeSeconds += secondsSince(t0);
    report.files += static_cast<size_t>(pc.grid.size[2]);
    report.seriesFolders.push_back(folder);

    t0 = std::chrono::steady_clock::now();
    const std::string name = exam.casts.size() > 1 ? pc.folder + "-true-surface.ply" : "true-surface.ply";
    const auto points = transformed(crownCastSurface(pc.cast, request.surfaceSpacing), pc.toPatient);
    writeSurfacePly(request.out / name, points);
    surfaceFiles[pc.cast.jaw] = name;
    surfacePoints[pc.cast.jaw] = points.size();
    report.surfaceSeconds += secondsSince(t0);
  }
  if (report.unbalancedRays > 0)
    report.warnings.push_back("open-mesh: " + std::to_string(report.unbalancedRays) +
                              " rays crossed the surfaces an odd number of times and were counted as air");

  const std::string json = crownGroundTruthJson(exam, surfaceFiles, surfacePoints);
  const auto path = request.out / "ground-truth.json";
  const auto tmp = request.out / ".ground-truth.json.tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throwIo(tmp.string(), "cannot create");
    f << json;
    if (!f.flush()) throwIo(tmp.string(), "cannot write");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throwIo(path.string(), "cannot rename the temporary file into place");
  return report;
}

}  // namespace divitor::phantom
