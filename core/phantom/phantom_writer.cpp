#include "core/phantom/phantom_writer.h"

#include <atomic>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error/error.h"
#include "core/phantom/ground_truth.h"
#include "core/phantom/true_surface.h"

namespace divitor::phantom {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int threadCount(int requested) {
  return std::max(1, requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency()));
}

void writeSeriesFiles(const std::filesystem::path& folder, const ExamLayout& layout, const SeriesPlan& plan,
                      const Volume& volume, const dicom::WriteOptions& options, int threads) {
  writeSeriesSlices(folder, seriesHeader(layout, plan), [&](int k) { return sliceHeader(layout, plan, k); }, volume,
                    options, threads);
}

}  // namespace

dicom::GenericHeader seriesHeader(const ExamLayout& layout, const SeriesPlan& plan) {
  dicom::GenericHeader h;
  h.patient = {layout.patientId, "PHANTOM^PLASTER", "", "O"};
  h.study.instanceUid = layout.studyUid;
  h.study.id = "1";
  h.study.date = "20250115";
  h.study.time = "093000";
  h.study.description = "DIVITOR phantom plaster";
  h.study.accessionNumber = layout.accessionNumber;
  h.series.instanceUid = plan.seriesUid;
  h.series.modality = "CT";
  h.series.description = plan.description;
  h.series.protocolName = "Plaster cast";
  h.series.date = h.study.date;
  h.series.time = "093" + std::to_string(plan.number) + "00";
  h.series.number = plan.number;
  h.equipment = {"DIVITOR phantom", "analytic plaster v1", "PHANTOM", "divitor phantom 1", "DIVITOR lab"};
  h.management.arch = plan.arch;
  return h;
}

dicom::InstanceHeader sliceHeader(const ExamLayout& layout, const SeriesPlan& plan, int k) {
  dicom::InstanceHeader in;
  in.sopClassUid = "1.2.840.10008.5.1.4.1.1.2";
  in.sopInstanceUid = phantomUid(layout.options.seed, layout.options.canonical(),
                                 "instance:" + plan.folder + ":" + std::to_string(k));
  in.instanceNumber = k + 1;
  in.acquisitionDate = in.contentDate = "20250115";
  in.acquisitionTime = in.contentTime = "093000";
  const Vec3 p = plan.grid.at(0, 0, k);
  in.position = p;
  in.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  in.pixelSpacing = std::array<double, 2>{plan.grid.spacing, plan.grid.spacing};
  in.sliceThickness = plan.grid.dz();
  in.sliceLocation = p.z;
  in.pixel = {plan.grid.size[1], plan.grid.size[0], 16, 12, 11, false, 1, "MONOCHROME2"};
  in.rescale = {1.0, -1024.0, true, "HU"};
  in.window = {400.0, 3000.0};
  return in;
}

void writeSeriesSlices(const std::filesystem::path& folder, const dicom::GenericHeader& header,
                       const std::function<dicom::InstanceHeader(int)>& sliceHeaderOf, const Volume& volume,
                       const dicom::WriteOptions& options, int threads) {
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto work = [&] {
    for (int k = next++; k < volume.size[2]; k = next++) {
      try {
        char name[32];
        std::snprintf(name, sizeof name, "CT%04d.dcm", k + 1);
        const std::span<const int16_t> pixels(volume.slice(k), volume.sliceVoxels());
        dicom::writeInstance(folder / name, header, sliceHeaderOf(k), pixels, options);
      } catch (...) {
        std::lock_guard lock(failureMutex);
        if (!failure) failure = std::current_exception();
        next = volume.size[2];
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threadCount(threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

dicom::WriteOptions prepareSeriesOutput(const std::filesystem::path& out, dicom::WriteSyntax syntax, bool acrNema,
                                        const std::string& frameOfReferenceUid) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throwIo(out.string(), "cannot create the output folder: " + ec.message());
  dicom::WriteOptions options;
  options.syntax = syntax;
  options.acrNema = acrNema;
  options.frameOfReferenceUid = frameOfReferenceUid;
  return options;
}

PhantomReport writePhantom(const PhantomRequest& request) {
  request.exam.validate();
  if (!(request.noiseSigma >= 0 && request.noiseSigma <= 500)) throwUsage("option --noise: out of range (0..500 HU)");
  if (!(request.surfaceSpacing >= 0.02 && request.surfaceSpacing <= 2))
    throwUsage("option --surface-spacing: out of range (0.02..2 mm)");
  const ExamLayout layout = layoutExam(request.exam);
  const int threads = threadCount(request.threads);
  PhantomReport report;

  const dicom::WriteOptions writeOptions =
      prepareSeriesOutput(request.out, request.syntax, request.acrNema, layout.frameOfReferenceUid);
  std::error_code ec;

  VoxeliseOptions vox;
  vox.noiseSigma = request.noiseSigma;
  vox.seed = request.exam.seed;
  vox.threads = threads;
  for (const SeriesPlan& plan : layout.series) {
    const auto folder = request.out / plan.folder;
    std::filesystem::create_directories(folder, ec);
    if (ec) throwIo(folder.string(), "cannot create the series folder: " + ec.message());
    if (!plan.coversCasts)
      report.warnings.push_back("short-stack: " + std::to_string(plan.grid.size[2]) + " slices do not cover the " +
                                plan.arch + " cast(s)");
    vox.noiseLabel = plan.folder;
    auto t0 = std::chrono::steady_clock::now();
    const std::clock_t cpu0 = std::clock();
    const Volume volume = voxelise(plan.grid, layout.casts, vox);
    report.voxeliseCpuSeconds += static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    report.voxeliseSeconds += secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    writeSeriesFiles(folder, layout, plan, volume, writeOptions, threads);
    report.writeSeconds += secondsSince(t0);
    report.files += static_cast<size_t>(plan.grid.size[2]);
    report.seriesFolders.push_back(folder);
  }

  GroundTruthInputs gt;
  gt.layout = &layout;
  gt.noiseSigma = request.noiseSigma;
  gt.surfaceSpacing = request.surfaceSpacing;
  gt.encoding = request.acrNema ? "acr-nema" : dicom::writeSyntaxName(request.syntax);
  gt.encodingUid = dicom::writeSyntaxUid(request.acrNema ? dicom::WriteSyntax::ImplicitLittle : request.syntax);
  const auto t0 = std::chrono::steady_clock::now();
  const bool both = layout.casts.size() > 1;
  for (const PlacedCast& pc : layout.casts) {
    const std::string name = both ? std::string(jawName(pc.cast.jaw)) + "-true-surface.ply" : "true-surface.ply";
    const auto points = transformed(sampleTrueSurface(pc.cast, request.surfaceSpacing), pc.toPatient);
    writeSurfacePly(request.out / name, points);
    gt.trueSurfaceFile[pc.cast.jaw] = name;
    gt.trueSurfacePoints[pc.cast.jaw] = points.size();
  }
  report.surfaceSeconds = secondsSince(t0);
  writeGroundTruth(request.out / "ground-truth.json", gt);
  return report;
}

}  // namespace divitor::phantom
