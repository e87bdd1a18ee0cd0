#include "core/dicom/series.h"

#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"

namespace divitor::dicom {

namespace fs = std::filesystem;

namespace {

bool isDicomDir(const fs::path& p) {
  std::string name = p.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return name == "DICOMDIR";
}

// One readable image: an instance's header (or one frame of it) and where it came from.
struct FoundImage {
  InstanceHeader header;
  fs::path file;
};

struct FoundSeries {
  GenericHeader header;  // of the first file of the series (instances cleared)
  std::vector<FoundImage> images;
};

std::string commonFolder(const std::vector<fs::path>& files) {
  if (files.empty()) return "";
  fs::path common = files.front().parent_path();
  for (const auto& f : files) {
    const fs::path p = f.parent_path();
    fs::path prefix;
    for (auto a = common.begin(), b = p.begin(); a != common.end() && b != p.end() && *a == *b; ++a, ++b) prefix /= *a;
    common = prefix;
  }
  return common.string();
}

std::string seriesLabel(const FoundSeries& s) {
  std::string label = s.header.series.instanceUid.empty() ? "(no SeriesInstanceUID)" : s.header.series.instanceUid;
  if (s.header.series.number) label += " #" + std::to_string(*s.header.series.number);
  if (!s.header.series.description.empty()) label += " '" + s.header.series.description + "'";
  label += ": " + std::to_string(s.images.size()) + " image(s), e.g. " + s.images.front().file.string();
  return label;
}

// Reads every file's header; unreadable DICOM files become Error issues, other files warnings.
std::map<std::string, FoundSeries> readHeaders(const std::vector<fs::path>& files, std::vector<SeriesIssue>& issues) {
  std::map<std::string, FoundSeries> bySeries;
  std::vector<std::string> notDicom;
  for (const auto& file : files) {
    try {
      const InstanceFile f = InstanceFile::open(file, PixelLoad::Deferred);
      const GenericHeader& h = f.header();
      FoundSeries& s = bySeries[h.series.instanceUid];
      if (s.images.empty()) {
        s.header = h;
        s.header.instances.clear();
      }
      for (const auto& instance : h.instances) {
        FoundImage image{instance, file};
        if (image.header.fileName.empty()) image.header.fileName = file.filename().string();
        s.images.push_back(std::move(image));
      }
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::Io || looksLikeDicom(file))
        issues.push_back({Severity::Error, "unreadable", e.what()});
      else
        notDicom.push_back(file.string());
    }
  }
  if (!notDicom.empty()) {
    std::string list;
    for (size_t i = 0; i < notDicom.size() && i < 5; ++i) list += (i ? ", " : "") + notDicom[i];
    if (notDicom.size() > 5) list += " and " + std::to_string(notDicom.size() - 5) + " more";
    issues.push_back({Severity::Warning, "not-dicom", "skipped " + std::to_string(notDicom.size()) + " file(s) that are not DICOM: " + list});
  }
  // A file that listed a series but no image (e.g. a header without frames) leaves nothing to assemble.
  for (auto it = bySeries.begin(); it != bySeries.end();) it = it->second.images.empty() ? bySeries.erase(it) : std::next(it);
  return bySeries;
}

// Picks the series to assemble, or nullptr with an Error issue.
FoundSeries* pickSeries(std::map<std::string, FoundSeries>& bySeries, const AssembleOptions& options,
                        std::vector<SeriesIssue>& issues) {
  if (!options.seriesInstanceUid.empty()) {
    const auto it = bySeries.find(options.seriesInstanceUid);
    if (it != bySeries.end()) return &it->second;
    std::string found;
    for (const auto& [uid, s] : bySeries) found += "\n  " + seriesLabel(s);
    issues.push_back({Severity::Error, "series-not-found",
                      "series " + options.seriesInstanceUid + " is not among the files; found:" + (found.empty() ? " none" : found)});
    return nullptr;
  }
  if (bySeries.size() == 1) return &bySeries.begin()->second;
  if (bySeries.empty()) {
    issues.push_back({Severity::Error, "no-instances", "no readable DICOM image among the files"});
    return nullptr;
  }
  std::string found;
  for (const auto& [uid, s] : bySeries) found += "\n  " + seriesLabel(s);
  issues.push_back({Severity::Error, "mixed-series",
                    "the files hold " + std::to_string(bySeries.size()) + " series (choose one by its SeriesInstanceUID):" + found});
  return nullptr;
}

bool framesEqual(const FoundImage& a, const FoundImage& b) {
  try {
    const InstanceFile fa = InstanceFile::open(a.file), fb = InstanceFile::open(b.file);
    const size_t n = static_cast<size_t>(a.header.pixel.rows) * static_cast<size_t>(a.header.pixel.columns);
    std::vector<int16_t> pa(n), pb(n);
    fa.decodeHu(static_cast<size_t>(a.header.frame), pa);
    fb.decodeHu(static_cast<size_t>(b.header.frame), pb);
    return pa == pb;
  } catch (const Error&) {
    return false;  // undecodable: cannot prove them the same, so report the duplicate as an error
  }
}

// The work of one file: its frames and where each goes in the volume.
struct FileJob {
  fs::path file;
  std::vector<std::pair<int, int>> frameToSlice;
};

std::vector<FileJob> fileJobs(const std::vector<SliceSource>& slices) {
  std::vector<FileJob> jobs;
  std::map<fs::path, size_t> at;
  for (const auto& s : slices) {
    auto [it, fresh] = at.try_emplace(s.file, jobs.size());
    if (fresh) jobs.push_back({s.file, {}});
    jobs[it->second].frameToSlice.emplace_back(s.frame, s.slice);
  }
  return jobs;
}

// The volume is hundreds of MB written once: with transparent huge pages on request
// (Debian's default "madvise"), first touch costs one fault per 2 MiB instead of per 4 KiB.
void allocateVoxels(Volume& volume) {
  const size_t n = volume.voxelCount();
  volume.hu.reserve(n);
  const auto begin = reinterpret_cast<uintptr_t>(volume.hu.data());
  const uintptr_t page = 4096;
  const uintptr_t first = (begin + page - 1) & ~(page - 1);
  const uintptr_t end = (begin + n * sizeof(int16_t)) & ~(page - 1);
  if (end > first) ::madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);  // advice only: failure is harmless
  volume.hu.resize(n);
}

// Missing slices (allowed by the options): linear interpolation between the decoded neighbours.
void fillGaps(const std::vector<SliceSource>& slices, Volume& volume) {
  std::vector<int> decoded;
  for (const auto& s : slices) decoded.push_back(s.slice);
  std::sort(decoded.begin(), decoded.end());
  const size_t n = volume.sliceVoxels();
  for (size_t g = 0; g + 1 < decoded.size(); ++g) {
    const int a = decoded[g], b = decoded[g + 1];
    for (int k = a + 1; k < b; ++k) {
      const double w = static_cast<double>(k - a) / (b - a);
      const int16_t* pa = volume.slice(a);
      const int16_t* pb = volume.slice(b);
      int16_t* out = volume.slice(k);
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<int16_t>(std::lround((1 - w) * pa[i] + w * pb[i]));
    }
  }
}

}  // namespace

bool AssembledSeries::ok() const {
  return std::none_of(issues.begin(), issues.end(), [](const SeriesIssue& i) { return i.severity == Severity::Error; });
}

std::string AssembledSeries::errorSummary() const {
  std::string s;
  for (const auto& i : issues)
    if (i.severity == Severity::Error) s += (s.empty() ? "" : "\n") + i.code + ": " + i.message;
  return s;
}

bool looksLikeDicom(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char b[132] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  const auto got = in.gcount();
  if (got >= 132 && b[128] == 'D' && b[129] == 'I' && b[130] == 'C' && b[131] == 'M') return true;
  if (got < 8) return false;
  const unsigned le = b[0] | (b[1] << 8), be = (b[0] << 8) | b[1];
  return le == 0x0002 || le == 0x0008 || be == 0x0002 || be == 0x0008;
}

std::vector<fs::path> collectFiles(const std::vector<fs::path>& paths) {
  std::vector<fs::path> files;
  for (const auto& p : paths) {
    std::error_code ec;
    const auto status = fs::status(p, ec);
    if (ec || !fs::exists(status)) throwBadInput(p.string(), "no such file or directory");
    if (fs::is_regular_file(status)) {
      files.push_back(p);
      continue;
    }
    if (!fs::is_directory(status)) throwBadInput(p.string(), "neither a regular file nor a directory");
    for (fs::recursive_directory_iterator it(p, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
         it.increment(ec)) {
      if (it->is_regular_file(ec) && !isDicomDir(it->path())) files.push_back(it->path());
    }
    if (ec) throwIo(p.string(), "cannot list the directory: " + ec.message());
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

AssembledSeries assembleSeries(const std::vector<fs::path>& files, const AssembleOptions& options) {
  AssembledSeries result;
  result.source = commonFolder(files);
  auto bySeries = readHeaders(files, result.issues);
  FoundSeries* chosen = pickSeries(bySeries, options, result.issues);
  if (!chosen) return result;

  std::vector<InstanceHeader> headers;
  for (const auto& image : chosen->images) headers.push_back(image.header);
  const auto& images = chosen->images;
  const SliceOrdering ordering = orderSlices(headers, options.ordering, [&](size_t a, size_t b) {
    return framesEqual(images[a], images[b]);
  });

  result.header = chosen->header;
  result.header.geometry = ordering.geometry;
  result.issues.insert(result.issues.end(), ordering.issues.begin(), ordering.issues.end());
  for (const auto& issue : result.issues)
    if (issue.severity == Severity::Warning) result.header.warnings.push_back(issue.code + ": " + issue.message);
  if (!result.ok()) return result;
  for (size_t n = 0; n < ordering.order.size(); ++n) {
    const FoundImage& image = images[ordering.order[n]];
    result.header.instances.push_back(image.header);
    result.slices.push_back({image.file, image.header.frame, ordering.sliceIndex[n]});
  }
  return result;
}

Volume loadVolume(const AssembledSeries& series, int threads) {
  if (!series.ok()) throwBadInput(series.source, series.errorSummary());
  const SeriesGeometry& g = series.header.geometry;
  if (!g.valid || series.slices.empty()) throwBadInput(series.source, "no series geometry to build a volume from");
  Volume volume;
  volume.size = g.size;
  volume.spacing = g.spacing;
  volume.origin = g.origin;
  volume.axes = g.axes;
  allocateVoxels(volume);

  const std::vector<FileJob> jobs = fileJobs(series.slices);
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto work = [&] {
    for (size_t j = next++; j < jobs.size(); j = next++) {
      try {
        const InstanceFile file = InstanceFile::open(jobs[j].file, PixelLoad::Deferred);
        for (const auto& [frame, k] : jobs[j].frameToSlice)
          file.decodeHu(static_cast<size_t>(frame), std::span<int16_t>(volume.slice(k), volume.sliceVoxels()));
      } catch (...) {
        const std::lock_guard lock(failureMutex);
        if (!failure) failure = std::current_exception();
        next = jobs.size();  // the others stop at their next file
      }
    }
  };
  const int helpers = std::clamp(threads, 1, 16) - 1;
  std::vector<std::thread> pool;
  for (int t = 0; t < helpers && static_cast<size_t>(t + 1) < jobs.size(); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  fillGaps(series.slices, volume);
  return volume;
}

}  // namespace divitor::dicom
