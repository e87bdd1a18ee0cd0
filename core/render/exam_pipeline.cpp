#include "core/render/exam_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>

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
#include "core/render/exam_folder.h"
#include "core/render/manifest_measurements.h"
#include "core/render/model_views.h"
#include "core/render/occlusion_stage.h"
#include "core/render/stage_cache.h"
#include "core/render/teeth_stage.h"
#include "core/surface/volume_surface.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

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

// An arch the batch gives, with the stage that loads its series and the volume once loaded.
struct PlannedArch {
  batch::Arch arch = batch::Arch::Maxillary;
  std::string volumeStage;  // "<role>/volume" of its series ("both/volume" for one series of both casts)
  std::optional<ArchVolume> volume;
};

// Every batch value surfaceOptions reads, as canonical text: the surface's stage-cache key
// (stage_cache.h) must change with each of them.
std::string surfaceSettings(const batch::RenderBatch& b) {
  const auto& p = b.preprocessing;
  char text[256];
  std::snprintf(text, sizeof text, "threshold %.17g auto %d brightness %.17g contrast %.17g smoothing %.17g rotation %.17g %.17g %.17g",
                b.segmentation.thresholdHu.value_or(0), b.segmentation.thresholdHu ? 0 : 1, p.brightness, p.contrast,
                p.smoothing, p.rotation.x, p.rotation.y, p.rotation.z);
  return text;
}

// The occlusion stage needs both arches and runs for the outputs that use it.
bool needsOcclusion(const batch::RenderBatch& b, const std::vector<PlannedArch>& arches) {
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

// Runs the stages: times and logs each, skips one whose needs did not finish, and turns a
// failure on the input into the stage's outcome (undoing its files) while any other
// failure ends the render.
class StageRunner {
 public:
  StageRunner(PipelineResult& result, const StageObserver& observer, const StageFault& fault, const ExamFolder& folder)
      : result_(result), observer_(observer), fault_(fault), folder_(folder) {}

  template <class F>
  bool run(const std::string& stage, const std::vector<std::string>& needs, F&& f) {
    for (const std::string& need : needs) {
      const StageOutcome* o = outcome(need);
      if (o && o->status == StageStatus::Done) continue;
      const std::string cause = o ? o->cause : need;
      result_.outcomes.push_back({stage, StageStatus::Skipped, "needs " + need, cause});
      return false;
    }
    const ExamFolder::Mark mark = folder_.mark(result_.files);
    const auto t0 = Clock::now();
    try {
      if (fault_.stage == stage) {
        if (fault_.transient) throwIo("DIVITOR_RENDER_FAULT", "injected transient failure of stage " + stage);
        throwBadInput("DIVITOR_RENDER_FAULT", "injected failure of stage " + stage);
      }
      f();
    } catch (const Error& e) {
      record(stage, t0);
      if (e.kind() != ErrorKind::BadInput && e.kind() != ErrorKind::Unsupported) throw;
      folder_.rollback(mark, result_.files);
      result_.outcomes.push_back({stage, StageStatus::Failed, e.what(), stage});
      lastFailure_ = std::current_exception();
      return false;
    } catch (...) {
      record(stage, t0);
      throw;
    }
    record(stage, t0);
    result_.outcomes.push_back({stage, StageStatus::Done, "", ""});
    return true;
  }

  const StageOutcome* outcome(const std::string& stage) const {
    for (const StageOutcome& o : result_.outcomes)
      if (o.stage == stage) return &o;
    return nullptr;
  }
  bool done(const std::string& stage) const {
    const StageOutcome* o = outcome(stage);
    return o && o->status == StageStatus::Done;
  }
  // The error of the last stage that failed on its input.
  std::exception_ptr lastFailure() const { return lastFailure_; }

 private:
  void record(const std::string& stage, Clock::time_point t0) {
    result_.stages.push_back({stage, std::chrono::duration<double>(Clock::now() - t0).count()});
    if (observer_) observer_(result_.stages.back());
  }
  PipelineResult& result_;
  const StageObserver& observer_;
  const StageFault& fault_;
  const ExamFolder& folder_;
  std::exception_ptr lastFailure_;
};

// Which stage makes each output the batch asked for ("" arch: exam-wide).
struct OutputSource {
  batch::Output output;
  std::string arch;
  std::string stage;
};

std::vector<protocol::MissingOutput> missingOutputs(const std::vector<OutputSource>& sources, const StageRunner& runner) {
  std::vector<protocol::MissingOutput> missing;
  for (const OutputSource& src : sources) {
    const StageOutcome* o = runner.outcome(src.stage);
    if (!o || o->status == StageStatus::Done) continue;
    const StageOutcome* cause = runner.outcome(o->cause);
    missing.push_back({batch::outputName(src.output), src.arch, o->cause, cause ? cause->reason : o->reason});
  }
  return missing;
}

}  // namespace

const char* stageStatusName(StageStatus status) {
  switch (status) {
    case StageStatus::Done: return "done";
    case StageStatus::Skipped: return "skipped";
    case StageStatus::Failed: return "failed";
  }
  return "?";
}

std::string attentionOf(const std::vector<protocol::MissingOutput>& missing) {
  // One clause per failed stage: what it took away, then why.
  std::vector<std::string> stages;
  for (const auto& m : missing)
    if (std::find(stages.begin(), stages.end(), m.stage) == stages.end()) stages.push_back(m.stage);
  std::string text;
  for (const std::string& stage : stages) {
    std::string outputs, reason;
    for (const auto& m : missing) {
      if (m.stage != stage) continue;
      outputs += (outputs.empty() ? "" : ", ") + m.output + (m.arch.empty() ? "" : " (" + m.arch + ")");
      reason = m.reason;
    }
    text += (text.empty() ? "" : "; ") + std::string("missing ") + outputs + " (" + stage + " failed: " + reason + ")";
  }
  return text;
}

PipelineResult renderExam(const batch::RenderBatch& b, const fs::path& batchFile, const fs::path& outDir,
                          const PipelineOptions& options, const StageObserver& observer) {
  PipelineResult result;
  const ExamFolder folder(outDir);
  StageRunner runner(result, observer, options.fault, folder);
  const StageCache cache(options.stageCache);
  for (const char* sub : {"cuts", "snapshots", "volume", "previews"}) fs::create_directories(outDir / sub);

  // Each series is loaded by its own stage: an arch whose series cannot be read is missing
  // from the exam and the other one is rendered. Without any volume an exam has nothing to
  // show: that failure is the job's. (The batch reader has refused two series for one arch.)
  std::vector<PlannedArch> arches;
  for (const auto& series : b.series) {
    const std::string stage = std::string(batch::archName(series.role)) + "/volume";
    std::vector<ArchVolume> loaded;
    runner.run(stage, {}, [&] { loaded = loadSeriesVolumes(series, options.archiveRoot, options.threads); });
    const std::vector<batch::Arch> given = series.role == batch::Arch::Both
                                               ? std::vector<batch::Arch>{batch::Arch::Maxillary, batch::Arch::Mandible}
                                               : std::vector<batch::Arch>{series.role};
    for (const batch::Arch arch : given) {
      PlannedArch planned{arch, stage, std::nullopt};
      for (ArchVolume& av : loaded)
        if (av.arch == arch) planned.volume = std::move(av);
      arches.push_back(std::move(planned));
    }
  }
  std::sort(arches.begin(), arches.end(), [](const PlannedArch& x, const PlannedArch& y) { return x.arch < y.arch; });
  if (std::none_of(arches.begin(), arches.end(), [](const PlannedArch& a) { return a.volume.has_value(); }))
    std::rethrow_exception(runner.lastFailure());
  const bool occlusion = needsOcclusion(b, arches);
  const bool teethWanted = wants(b, batch::Output::ToothMeshes) || wants(b, batch::Output::Measurements);
  std::vector<CutRecord> cuts;  // each done cut stage's record, for cuts.xml
  std::vector<OutputSource> sources;

  std::vector<ArchModel> models;
  for (PlannedArch& planned : arches) {
    ArchModel model;
    model.role = batch::archName(planned.arch);
    const std::string& role = model.role;
    const std::string& volumeStage = planned.volumeStage;
    // Only dereferenced by stages that need volumeStage, which run when it is done.
    ArchVolume* const volume = planned.volume ? &*planned.volume : nullptr;
    const std::string surfaceStage = role + "/surface", validateStage = role + "/validate";
    auto source = [&](batch::Output o, const std::string& stage) {
      if (wants(b, o)) sources.push_back({o, role, stage});
    };
    if (occlusion) runner.run(role + "/marks", {volumeStage}, [&] { model.mark = archReferenceMark(*volume, b.referenceMarks); });
    std::optional<surface::VolumeSurface> s;
    bool reused = false;
    std::string digest;  // of the arch's voxels, for the keys of its cached stages
    auto keyOf = [&](std::string_view stage, std::string_view settings) {
      if (!cache.enabled()) return std::string();
      if (digest.empty()) digest = volumeDigest(volume->volume);
      return stageKey(digest, stage, settings);
    };
    runner.run(surfaceStage, {volumeStage}, [&] {
      const std::string key = keyOf("surface", surfaceSettings(b));
      if (auto hit = findSurface(cache, b.examCode, role, key)) {
        s.emplace();
        s->mesh = std::move(hit->mesh);
        s->isoValue = hit->isoValue;
        s->stats.fallbacks = hit->fallbackSlabs;
        reused = true;
        return;
      }
      s = surface::surfaceFromVolume(volume->volume, surfaceOptions(b, volume->volume, options.threads));
      if (s->mesh.triangles.empty()) throwBadInput(volume->seriesDirectory.string(), "no plaster surface found in the " + role + " series");
      storeSurface(cache, b.examCode, role, key, {s->mesh, s->isoValue, s->stats.fallbacks + s->stats.unresolved});
    });
    runner.run(validateStage, {surfaceStage}, [&] {
      ValidationOptions vo;
      vo.checkSelfIntersections = false;  // checked by the tests; too slow for every night's exam
      const MeshReport report = validateMesh(s->mesh, vo);
      model.closed = report.closed();
      result.arches.push_back({role, report.faces, report.vertices, report.components, report.closed(),
                               static_cast<int>(s->stats.fallbacks + s->stats.unresolved), reused});
    });
    if (teethWanted) {
      runner.run(role + "/teeth", {volumeStage}, [&] {
        const TeethKey teethKey = [&](std::string_view settings) { return keyOf("teeth", settings); };
        if (auto hit = findArchTeeth(cache, b.examCode, *volume, b, teethKey)) {
          model.teeth = std::move(*hit);
          result.teethReused.push_back(role);
        } else {
          model.teeth = segmentArchTeeth(*volume, b, options.threads);
          storeArchTeeth(cache, b.examCode, *volume, b, teethKey, model.teeth);
        }
        // No grid could be proposed: the arch has no teeth, and the exam says so (the
        // failure stays in model.teeth for teeth.xml).
        if (!model.teeth.failure.empty())
          throw Error(ErrorKind::BadInput, "the automatic tooth grid of the " + role + " arch", model.teeth.failure);
        if (wants(b, batch::Output::ToothMeshes)) writeArchTeeth(model.teeth, outDir, result.files);
      });
      source(batch::Output::ToothMeshes, role + "/teeth");
    }
    if (wants(b, batch::Output::ArchStl) || wants(b, batch::Output::ArchPly)) {
      runner.run(role + "/meshes", {surfaceStage}, [&] {
        if (wants(b, batch::Output::ArchStl)) {
          writeStl(s->mesh, outDir / (role + ".stl"));
          result.files.push_back(role + ".stl");
        }
        if (wants(b, batch::Output::ArchPly)) {
          writePly(s->mesh, outDir / (role + ".ply"));
          result.files.push_back(role + ".ply");
        }
      });
      source(batch::Output::ArchStl, role + "/meshes");
      source(batch::Output::ArchPly, role + "/meshes");
    }
    if (wants(b, batch::Output::Cuts)) {
      std::optional<CutRecord> cut;
      if (runner.run(role + "/cuts", {validateStage}, [&] {
            cut = writeCut(s->mesh, midSagittalPlane(s->mesh), model.closed, role + "-midsagittal", outDir, result.files)
                      .record;
          }))
        cuts.push_back(std::move(*cut));
      source(batch::Output::Cuts, role + "/cuts");
    }
    if (wants(b, batch::Output::Snapshots)) {
      runner.run(role + "/snapshots", {surfaceStage},
                 [&] { writeSnapshots(s->mesh, kArchViews, role, b.examCode, outDir, result.files); });
      source(batch::Output::Snapshots, role + "/snapshots");
    }
    if (wants(b, batch::Output::Volume)) {
      runner.run(role + "/volume-files", {surfaceStage}, [&] {
        writeLightVolume(volume->volume, s->isoValue, outDir / ("volume/" + role + ".nrrd"), options.threads);
        result.files.push_back("volume/" + role + ".nrrd");
      });
      source(batch::Output::Volume, role + "/volume-files");
    }
    if (wants(b, batch::Output::Previews)) {
      runner.run(role + "/preview", {volumeStage}, [&] {
        writePngPreview(volume->volume, outDir / ("previews/" + role + ".png"));
        result.files.push_back("previews/" + role + ".png");
      });
      source(batch::Output::Previews, role + "/preview");
    }
    if (volume) volume->volume = Volume{};  // free it before the next arch
    if (s) model.mesh = std::move(s->mesh);
    models.push_back(std::move(model));
  }

  // The occlusion correction, computed once, for the occluded model.
  std::optional<ortho::OcclusionCorrection> correction;
  if (occlusion) {
    const ArchModel &upper = models[0], &lower = models[1];
    runner.run("occlusion", {"maxillary/marks", "mandible/marks"}, [&] {
      correction = ortho::computeOcclusion(*upper.mark, *lower.mark, b.examCode);
      writeOcclusionXml(*upper.mark, *lower.mark, *correction, b.examCode, outDir / "occlusion.xml");
      result.files.push_back("occlusion.xml");
    });
    std::optional<CutRecord> cut;
    if (runner.run("occluded-model", {"occlusion", "maxillary/validate", "mandible/validate"}, [&] {
          Mesh upperInOcclusion = upper.mesh, lowerInOcclusion = lower.mesh;
          transformMesh(upperInOcclusion, correction->maxillary);
          transformMesh(lowerInOcclusion, correction->mandible);
          const Mesh occluded = ortho::occludedModel(upper.mesh, lower.mesh, *correction);
          writeStl(occluded, outDir / "occluded.stl");
          writePly(occluded, outDir / "occluded.ply");
          result.files.push_back("occluded.stl");
          result.files.push_back("occluded.ply");
          // The occluded model's mid-sagittal section shows where the incisors meet.
          const bool closed = upper.closed && lower.closed;
          if (wants(b, batch::Output::Cuts)) {
            const Plane plane = midSagittalPlane(occluded);
            WrittenCut written = writeCut(occluded, plane, closed, "occluded-midsagittal", outDir, result.files);
            addSectionContacts(written.record, upperInOcclusion, lowerInOcclusion, kContactToleranceMm);
            cut = std::move(written.record);
            if (wants(b, batch::Output::Snapshots)) {
              SnapshotOptions so;
              so.label = b.examCode + " occluded mid-sagittal cut";
              writePng(renderSnapshot(written.kept, viewOfCut(plane), so).image,
                       outDir / "snapshots/occluded-midsagittal-cut.png");
              result.files.push_back("snapshots/occluded-midsagittal-cut.png");
            }
          }
          if (wants(b, batch::Output::Snapshots))
            writeSnapshots(occluded, kOccludedViews, "occluded", b.examCode, outDir, result.files);
        }) &&
        cut)
      cuts.push_back(std::move(*cut));
    sources.push_back({batch::Output::OccludedModel, "", "occluded-model"});
  }

  if (wants(b, batch::Output::Measurements)) {
    std::vector<std::string> teethStages;
    for (const auto& m : models)
      if (runner.done(m.role + "/teeth")) teethStages.push_back(m.role + "/teeth");
    // Needs the teeth of one arch at least; an arch whose teeth failed is left out.
    const std::vector<std::string> needs = teethStages.empty() ? std::vector<std::string>{models.front().role + "/teeth"}
                                                               : teethStages;
    runner.run("measurements", needs, [&] {
      // Parallel to the occlusal plane through the cusps of each arch (README "Measurements",
      // Frame), not the box's axis: a cast sits in the box by its base, not its cusps.
      ortho::MeasureOptions mo;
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
    });
    sources.push_back({batch::Output::Measurements, "", "measurements"});
  }
  if (std::any_of(models.begin(), models.end(), [](const ArchModel& m) { return m.teeth.attempted; })) {
    runner.run("teeth-records", {}, [&] {
      std::vector<ArchTeeth> teeth;
      for (auto& m : models) teeth.push_back(std::move(m.teeth));  // last use
      std::vector<ArchVolume> loaded;  // their slice numbering (the voxels are freed by now)
      for (const PlannedArch& a : arches)
        if (a.volume) loaded.push_back(*a.volume);
      writeTeethRecords(teeth, loaded, b, outDir, result.files);
    });
    if (wants(b, batch::Output::ToothMeshes)) sources.push_back({batch::Output::ToothMeshes, "", "teeth-records"});
  }

  runner.run("records", {}, [&] {
    if (!cuts.empty()) {
      writeCutsXml(cuts, b.examCode, outDir / "cuts/cuts.xml");
      result.files.push_back("cuts/cuts.xml");
    }
    fs::copy_file(batchFile, outDir / "render.xml");
    result.files.push_back("render.xml");
  });
  if (wants(b, batch::Output::Cuts)) sources.push_back({batch::Output::Cuts, "", "records"});
  result.missing = missingOutputs(sources, runner);
  // The manifest cannot fail on the input: any failure here is the render's.
  const auto t0 = Clock::now();
  std::vector<protocol::Measurement> measured;
  if (fs::exists(outDir / "measurements.xml")) measured = readManifestMeasurements(outDir / "measurements.xml");
  folder.seal(b.examCode, std::move(measured), result.missing);
  result.stages.push_back({"manifest", std::chrono::duration<double>(Clock::now() - t0).count()});
  if (observer) observer(result.stages.back());
  result.outcomes.push_back({"manifest", StageStatus::Done, "", ""});
  return result;
}

}  // namespace divitor::render
