#include "core/render/exam_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"
#include "core/image/nrrd.h"
#include "core/image/png_preview.h"
#include "core/mesh/plane_cut.h"
#include "core/mesh/ply.h"
#include "core/mesh/snapshot.h"
#include "core/mesh/stl.h"
#include "core/mesh/validation.h"
#include "core/protocol/exam_manifest.h"
#include "core/render/arch_volumes.h"
#include "core/surface/volume_surface.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

class StageTimer {
 public:
  StageTimer(PipelineResult& result, const StageObserver& observer) : result_(result), observer_(observer) {}
  template <class F>
  auto run(const std::string& stage, F&& f) {
    const auto t0 = Clock::now();
    struct Report {
      StageTimer& timer;
      const std::string& stage;
      Clock::time_point t0;
      ~Report() { timer.record(stage, std::chrono::duration<double>(Clock::now() - t0).count()); }
    } report{*this, stage, t0};
    return f();
  }

 private:
  void record(const std::string& stage, double seconds) {
    result_.stages.push_back({stage, seconds});
    if (observer_) observer_(result_.stages.back());
  }
  PipelineResult& result_;
  const StageObserver& observer_;
};

bool wants(const batch::RenderBatch& b, batch::Output o) {
  return std::find(b.outputs.begin(), b.outputs.end(), o) != b.outputs.end();
}

surface::VolumeSurfaceOptions surfaceOptions(const batch::RenderBatch& b, const Volume& volume, int threads) {
  const auto& p = b.preprocessing;
  if (p.rotation.x != 0 || p.rotation.y != 0)
    throwUnsupported("<preprocessing><rotation>", "rotation about the x or y axis is not supported (only z, in the slice plane)");
  surface::VolumeSurfaceOptions o;
  o.contours.thresholdHu = b.segmentation.thresholdHu;
  o.contours.preprocessing.brightness = p.brightness;
  o.contours.preprocessing.contrast = p.contrast;
  o.contours.preprocessing.smoothingSigma = p.smoothing / std::max(volume.spacing.x, 1e-6);  // mm → pixels
  o.contours.preprocessing.rotationDegrees = p.rotation.z;
  o.threads = std::max(1, threads);
  return o;
}

// The mid-sagittal cut of an arch: the plane x = centre of the mesh's extent, the
// patient's left half kept, capped when the mesh is closed.
void writeMidSagittalCut(const Mesh& mesh, bool closed, const std::string& role, const fs::path& outDir,
                         pugi::xml_node cuts, std::vector<std::string>& files) {
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (const auto& v : mesh.vertices) {
    lo = std::min(lo, v.x);
    hi = std::max(hi, v.x);
  }
  const Plane plane{{0.5 * (lo + hi), 0, 0}, {-1, 0, 0}};
  // The cap needs section loops that neither cross nor touch; where the surface
  // self-intersects they may, and the cut is then written open (the section lines are
  // what shows the contacts) with the reason in cuts.xml.
  std::string capFailure;
  PlaneCut cut;
  try {
    cut = cutByPlane(mesh, plane, closed);
  } catch (const Error& e) {
    if (!closed) throw;
    capFailure = e.what();
    cut = cutByPlane(mesh, plane, false);
  }
  const bool capped = closed && capFailure.empty();
  const std::string name = "cuts/" + role + "-midsagittal.stl";
  writeStl(cut.kept, outDir / name);
  files.push_back(name);
  auto node = cuts.append_child("cut");
  node.append_attribute("arch") = role.c_str();
  node.append_attribute("file") = name.c_str();
  node.append_attribute("plane-x-mm") = plane.point.x;
  node.append_attribute("capped") = capped;
  if (!capFailure.empty()) node.append_attribute("cap-failure") = capFailure.c_str();
  for (const auto& s : cut.sections) {
    auto sec = node.append_child("section");
    sec.append_attribute("length-mm") = s.length;
    sec.append_attribute("closed") = s.closed;
    sec.append_attribute("points") = static_cast<unsigned long long>(s.points.size());
  }
}

void writeSnapshots(const Mesh& mesh, const std::string& role, const std::string& exam, const fs::path& outDir,
                    std::vector<std::string>& files) {
  for (auto view : {StandardView::Occlusal, StandardView::Frontal, StandardView::Left, StandardView::Right}) {
    SnapshotOptions o;
    o.label = exam + " " + role;
    const Snapshot s = renderSnapshot(mesh, standardView(view), o);
    const std::string name = "snapshots/" + role + "-" + standardViewName(view) + ".png";
    writePng(s.image, outDir / name);
    files.push_back(name);
  }
}

}  // namespace

PipelineResult renderExam(const batch::RenderBatch& b, const fs::path& batchFile, const fs::path& outDir,
                          const PipelineOptions& options, const StageObserver& observer) {
  PipelineResult result;
  StageTimer timer(result, observer);
  for (const char* sub : {"cuts", "snapshots", "volume", "previews"}) fs::create_directories(outDir / sub);

  auto arches = timer.run("volumes", [&] { return loadArchVolumes(b, options.archiveRoot, options.threads); });
  pugi::xml_document cutsDoc;
  auto cuts = cutsDoc.append_child("cuts");
  cuts.append_attribute("exam") = b.examCode.c_str();

  for (auto& av : arches) {
    const std::string role = batch::archName(av.arch);
    const auto s = timer.run(role + "/surface", [&] {
      return surface::surfaceFromVolume(av.volume, surfaceOptions(b, av.volume, options.threads));
    });
    if (s.mesh.triangles.empty()) throwBadInput(av.seriesDirectory.string(), "no plaster surface found in the " + role + " series");
    const MeshReport report = timer.run(role + "/validate", [&] {
      ValidationOptions vo;
      vo.checkSelfIntersections = false;  // checked by the tests; too slow for every night's exam
      return validateMesh(s.mesh, vo);
    });
    result.arches.push_back({role, report.faces, report.vertices, report.components, report.closed(),
                             static_cast<int>(s.stats.fallbacks + s.stats.unresolved)});
    timer.run(role + "/meshes", [&] {
      if (wants(b, batch::Output::ArchStl)) {
        writeStl(s.mesh, outDir / (role + ".stl"));
        result.files.push_back(role + ".stl");
      }
      if (wants(b, batch::Output::ArchPly)) {
        writePly(s.mesh, outDir / (role + ".ply"));
        result.files.push_back(role + ".ply");
      }
      return 0;
    });
    if (wants(b, batch::Output::Cuts))
      timer.run(role + "/cuts", [&] {
        writeMidSagittalCut(s.mesh, report.closed(), role, outDir, cuts, result.files);
        return 0;
      });
    if (wants(b, batch::Output::Snapshots))
      timer.run(role + "/snapshots", [&] {
        writeSnapshots(s.mesh, role, b.examCode, outDir, result.files);
        return 0;
      });
    timer.run(role + "/volume-files", [&] {
      if (wants(b, batch::Output::Volume)) {
        NrrdWriteOptions no;
        no.threads = std::max(1, options.threads);
        writeNrrd(av.volume, outDir / ("volume/" + role + ".nrrd"), no);
        result.files.push_back("volume/" + role + ".nrrd");
      }
      if (wants(b, batch::Output::Previews)) {
        writePngPreview(av.volume, outDir / ("previews/" + role + ".png"));
        result.files.push_back("previews/" + role + ".png");
      }
      return 0;
    });
    av.volume = Volume{};  // free it before the next arch
  }

  timer.run("manifest", [&] {
    if (cuts.first_child()) {
      cutsDoc.save_file((outDir / "cuts/cuts.xml").c_str(), "  ");
      result.files.push_back("cuts/cuts.xml");
    }
    fs::copy_file(batchFile, outDir / "render.xml");
    result.files.push_back("render.xml");
    for (const char* sub : {"cuts", "snapshots", "volume", "previews"})
      if (fs::is_empty(outDir / sub)) fs::remove(outDir / sub);
    protocol::writeExamManifest(outDir, protocol::scanExamFolder(outDir, b.examCode));
    return 0;
  });
  return result;
}

}  // namespace divitor::render
