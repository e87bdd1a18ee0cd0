#include "core/render/exam_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"
#include "core/image/nrrd.h"
#include "core/image/png_preview.h"
#include "core/image/volume_crop.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "core/mesh/rigid_transform.h"
#include "core/mesh/validation.h"
#include "core/protocol/exam_manifest.h"
#include "core/ortho/measurements.h"
#include "core/ortho/measurements_xml.h"
#include "core/ortho/occlusion.h"
#include "core/render/arch_volumes.h"
#include "core/render/model_views.h"
#include "core/render/occlusion_stage.h"
#include "core/render/teeth_stage.h"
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

// The occlusion stage needs both arches and runs for the outputs that use it.
bool needsOcclusion(const batch::RenderBatch& b, const std::vector<ArchVolume>& arches) {
  const bool both = arches.size() == 2 && arches[0].arch == batch::Arch::Maxillary && arches[1].arch == batch::Arch::Mandible;
  return both && wants(b, batch::Output::OccludedModel);
}

// Sections closer than this in a cut of the occluded model count as a contact: about the
// reconstruction's own accuracy, so touching teeth are not missed nor near ones invented.
constexpr double kContactToleranceMm = 0.3;

const std::vector<StandardView> kArchViews{StandardView::Occlusal, StandardView::Frontal, StandardView::Left, StandardView::Right};
const std::vector<StandardView> kOccludedViews{StandardView::Frontal, StandardView::Left, StandardView::Right};

// The light volume clinics open in 3D Slicer: the plaster's box and a margin for its
// partial-volume edge, not the scanner's whole field of air (a third of the bytes to gzip).
constexpr double kLightVolumeMarginMm = 2.0;

void writeLightVolume(const Volume& volume, double isoValue, const fs::path& file, int threads) {
  NrrdWriteOptions no;
  no.threads = std::max(1, threads);
  const VoxelBox box = materialBox(volume, isoValue, kLightVolumeMarginMm);
  if (box.empty())
    writeNrrd(volume, file, no);
  else
    writeNrrd(cropVolume(volume, box), file, no);
}

struct ArchModel {
  std::string role;
  Mesh mesh;
  bool closed = false;
  std::optional<ortho::NeedleMark> mark;
  ArchTeeth teeth;
};

}  // namespace

PipelineResult renderExam(const batch::RenderBatch& b, const fs::path& batchFile, const fs::path& outDir,
                          const PipelineOptions& options, const StageObserver& observer) {
  PipelineResult result;
  StageTimer timer(result, observer);
  for (const char* sub : {"cuts", "snapshots", "volume", "previews"}) fs::create_directories(outDir / sub);

  auto arches = timer.run("volumes", [&] { return loadArchVolumes(b, options.archiveRoot, options.threads); });
  const bool occlusion = needsOcclusion(b, arches);
  pugi::xml_document cutsDoc;
  auto cuts = cutsDoc.append_child("cuts");
  cuts.append_attribute("exam") = b.examCode.c_str();

  std::vector<ArchModel> models;
  for (auto& av : arches) {
    ArchModel model;
    model.role = batch::archName(av.arch);
    const std::string& role = model.role;
    if (occlusion) model.mark = timer.run(role + "/marks", [&] { return archReferenceMark(av, b.referenceMarks); });
    auto s = timer.run(role + "/surface", [&] {
      return surface::surfaceFromVolume(av.volume, surfaceOptions(b, av.volume, options.threads));
    });
    const double isoValue = s.isoValue;
    if (s.mesh.triangles.empty()) throwBadInput(av.seriesDirectory.string(), "no plaster surface found in the " + role + " series");
    const MeshReport report = timer.run(role + "/validate", [&] {
      ValidationOptions vo;
      vo.checkSelfIntersections = false;  // checked by the tests; too slow for every night's exam
      return validateMesh(s.mesh, vo);
    });
    model.closed = report.closed();
    result.arches.push_back({role, report.faces, report.vertices, report.components, report.closed(),
                             static_cast<int>(s.stats.fallbacks + s.stats.unresolved)});
    if (wants(b, batch::Output::ToothMeshes) || wants(b, batch::Output::Measurements)) {
      model.teeth = timer.run(role + "/teeth", [&] { return segmentArchTeeth(av, b, options.threads); });
      if (wants(b, batch::Output::ToothMeshes)) writeArchTeeth(model.teeth, outDir, result.files);
    }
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
        return writeCut(s.mesh, midSagittalPlane(s.mesh), model.closed, role + "-midsagittal", outDir, cuts, result.files);
      });
    if (wants(b, batch::Output::Snapshots))
      timer.run(role + "/snapshots", [&] {
        writeSnapshots(s.mesh, kArchViews, role, b.examCode, outDir, result.files);
        return 0;
      });
    timer.run(role + "/volume-files", [&] {
      if (wants(b, batch::Output::Volume)) {
        writeLightVolume(av.volume, isoValue, outDir / ("volume/" + role + ".nrrd"), options.threads);
        result.files.push_back("volume/" + role + ".nrrd");
      }
      if (wants(b, batch::Output::Previews)) {
        writePngPreview(av.volume, outDir / ("previews/" + role + ".png"));
        result.files.push_back("previews/" + role + ".png");
      }
      return 0;
    });
    av.volume = Volume{};  // free it before the next arch
    model.mesh = std::move(s.mesh);
    models.push_back(std::move(model));
  }

  if (occlusion)
    timer.run("occlusion", [&] {
      const ArchModel &upper = models[0], &lower = models[1];
      const auto correction = ortho::computeOcclusion(*upper.mark, *lower.mark, b.examCode);
      writeOcclusionXml(*upper.mark, *lower.mark, correction, b.examCode, outDir / "occlusion.xml");
      result.files.push_back("occlusion.xml");
      Mesh upperInOcclusion = upper.mesh, lowerInOcclusion = lower.mesh;
      transformMesh(upperInOcclusion, correction.maxillary);
      transformMesh(lowerInOcclusion, correction.mandible);
      const Mesh occluded = ortho::occludedModel(upper.mesh, lower.mesh, correction);
      writeStl(occluded, outDir / "occluded.stl");
      writePly(occluded, outDir / "occluded.ply");
      result.files.push_back("occluded.stl");
      result.files.push_back("occluded.ply");
      // The occluded model's mid-sagittal section shows where the incisors meet.
      const bool closed = upper.closed && lower.closed;
      if (wants(b, batch::Output::Cuts)) {
        const Plane plane = midSagittalPlane(occluded);
        const Mesh kept = writeCut(occluded, plane, closed, "occluded-midsagittal", outDir, cuts, result.files);
        appendSectionContacts(cuts.last_child(), upperInOcclusion, lowerInOcclusion, plane, kContactToleranceMm);
        if (wants(b, batch::Output::Snapshots)) {
          SnapshotOptions so;
          so.label = b.examCode + " occluded mid-sagittal cut";
          writePng(renderSnapshot(kept, viewOfCut(plane), so).image, outDir / "snapshots/occluded-midsagittal-cut.png");
          result.files.push_back("snapshots/occluded-midsagittal-cut.png");
        }
      }
      if (wants(b, batch::Output::Snapshots)) writeSnapshots(occluded, kOccludedViews, "occluded", b.examCode, outDir, result.files);
      return 0;
    });

  if (wants(b, batch::Output::Measurements))
    timer.run("measurements", [&] {
      // The occlusal axis of scanned casts is the box's axis the marks give; without marks
      // it is fitted to the teeth.
      ortho::MeasureOptions mo;
      if (occlusion) mo.occlusalAxis = ortho::computeOcclusion(*models[0].mark, *models[1].mark, b.examCode).errorVector;
      std::optional<ortho::ArchMeasurements> upper, lower;
      for (const auto& m : models) {
        if (m.teeth.result.teeth.empty()) continue;
        mo.where = b.examCode + " " + m.role + " teeth";
        auto measured = ortho::measureArch(m.teeth.result.teeth, m.teeth.arch, mo);
        (m.teeth.arch == batch::Arch::Maxillary ? upper : lower) = std::move(measured);
      }
      const auto exam = ortho::measureExam(std::move(upper), std::move(lower));
      ortho::writeMeasurementsXml(exam, outDir / "measurements.xml");
      ortho::writeMeasurementsCsv(exam, outDir / "measurements.csv");
      result.files.push_back("measurements.xml");
      result.files.push_back("measurements.csv");
      return 0;
    });
  if (std::any_of(models.begin(), models.end(), [](const ArchModel& m) { return m.teeth.attempted; }))
    timer.run("teeth-records", [&] {
      std::vector<ArchTeeth> teeth;
      for (auto& m : models) teeth.push_back(std::move(m.teeth));  // last use
      writeTeethRecords(teeth, arches, b, outDir, result.files);
      return 0;
    });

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
