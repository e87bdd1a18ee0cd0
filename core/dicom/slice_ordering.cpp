#include "core/dicom/slice_ordering.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace divitor::dicom {

namespace {

// Below these, differences are the rounding of the values written in the files.
constexpr double kCosineTolerance = 1e-3;        // orientation cosines
constexpr double kPixelSpacingTolerance = 1e-3;  // relative
constexpr double kSamePositionMm = 0.01;         // two slices closer than this along the normal coincide
constexpr double kExactGridFraction = 0.01;      // residual below 1% of a step is not worth a warning
constexpr double kTiltDegrees = 0.05;            // a stack this close to the normal is not tilted
constexpr double kCollinearPixels = 0.5;         // positions off the stack line by more than this many pixels

std::string mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

class IssueList {
 public:
  void error(std::string code, std::string message) { add(Severity::Error, std::move(code), std::move(message)); }
  void warning(std::string code, std::string message) { add(Severity::Warning, std::move(code), std::move(message)); }
  bool hasError() const {
    return std::any_of(issues.begin(), issues.end(), [](const SeriesIssue& i) { return i.severity == Severity::Error; });
  }
  std::vector<SeriesIssue> issues;

 private:
  void add(Severity s, std::string code, std::string message) {
    issues.push_back({s, std::move(code), std::move(message)});
  }
};

// "a, b, c and 4 more": messages stay readable for a series of hundreds of files.
std::string nameList(const std::vector<InstanceHeader>& all, const std::vector<size_t>& which) {
  constexpr size_t kShown = 5;
  std::string s;
  for (size_t n = 0; n < which.size() && n < kShown; ++n) {
    if (n) s += ", ";
    s += describeInstance(all[which[n]]);
  }
  if (which.size() > kShown) s += " and " + std::to_string(which.size() - kShown) + " more";
  return s;
}

template <typename Pred>
std::vector<size_t> indicesWhere(size_t n, Pred pred) {
  std::vector<size_t> out;
  for (size_t i = 0; i < n; ++i)
    if (pred(i)) out.push_back(i);
  return out;
}

void checkSize(const std::vector<InstanceHeader>& in, IssueList& issues) {
  const auto& ref = in.front().pixel;
  const auto invalid = indicesWhere(in.size(), [&](size_t i) { return in[i].pixel.rows <= 0 || in[i].pixel.columns <= 0; });
  if (!invalid.empty()) {
    issues.error("invalid-size", "no image size (Rows/Columns) in " + nameList(in, invalid));
    return;
  }
  const auto differ = indicesWhere(in.size(), [&](size_t i) {
    return in[i].pixel.rows != ref.rows || in[i].pixel.columns != ref.columns;
  });
  if (!differ.empty()) {
    const auto& d = in[differ.front()].pixel;
    issues.error("mixed-size", describeInstance(in.front()) + " is " + std::to_string(ref.columns) + "x" +
                                   std::to_string(ref.rows) + " but " + nameList(in, differ) + " differ (first: " +
                                   std::to_string(d.columns) + "x" + std::to_string(d.rows) + ")");
  }
}

// Every slice is decoded to HU on its own, so differing bit depths only deserve a note;
// a different number of samples per pixel is not one grey volume.
void checkEncoding(const std::vector<InstanceHeader>& in, IssueList& issues) {
  const auto& ref = in.front().pixel;
  const auto samples = indicesWhere(in.size(), [&](size_t i) { return in[i].pixel.samplesPerPixel != ref.samplesPerPixel; });
  if (!samples.empty()) {
    issues.error("mixed-pixel-encoding", "SamplesPerPixel differs from " + describeInstance(in.front()) + " in " +
                                             nameList(in, samples));
    return;
  }
  const auto bits = indicesWhere(in.size(), [&](size_t i) {
    const auto& p = in[i].pixel;
    return p.bitsAllocated != ref.bitsAllocated || p.bitsStored != ref.bitsStored || p.highBit != ref.highBit ||
           p.isSigned != ref.isSigned || p.photometric != ref.photometric;
  });
  if (!bits.empty())
    issues.warning("mixed-pixel-encoding", "bits allocated/stored, high bit, signedness or photometric differ from " +
                                               describeInstance(in.front()) + " in " + nameList(in, bits) +
                                               " (each slice is converted to HU on its own)");
}

void checkPixelSpacing(const std::vector<InstanceHeader>& in, IssueList& issues) {
  const auto missing = indicesWhere(in.size(), [&](size_t i) { return !in[i].pixelSpacing; });
  if (!missing.empty()) {
    issues.error("missing-pixel-spacing", "no (0028,0030) PixelSpacing nor a fallback in " + nameList(in, missing));
    return;
  }
  const auto invalid = indicesWhere(in.size(), [&](size_t i) {
    const auto& s = *in[i].pixelSpacing;
    return !(std::isfinite(s[0]) && std::isfinite(s[1]) && s[0] > 0 && s[1] > 0);
  });
  if (!invalid.empty()) {
    issues.error("invalid-pixel-spacing", "zero, negative or non-finite PixelSpacing in " + nameList(in, invalid));
    return;
  }
  const auto& ref = *in.front().pixelSpacing;
  const auto differ = indicesWhere(in.size(), [&](size_t i) {
    const auto& s = *in[i].pixelSpacing;
    return std::abs(s[0] - ref[0]) > kPixelSpacingTolerance * ref[0] ||
           std::abs(s[1] - ref[1]) > kPixelSpacingTolerance * ref[1];
  });
  if (!differ.empty())
    issues.error("mixed-pixel-spacing", describeInstance(in.front()) + " has PixelSpacing " + mm(ref[0]) + "\\" +
                                            mm(ref[1]) + " but " + nameList(in, differ) + " differ");
}

struct Frame {
  Vec3 row, column, normal;
};

std::optional<Frame> frameOf(const std::array<double, 6>& o) {
  for (double c : o)
    if (!std::isfinite(c)) return std::nullopt;
  const Vec3 r{o[0], o[1], o[2]}, c{o[3], o[4], o[5]};
  if (norm(r) < 0.5 || norm(c) < 0.5) return std::nullopt;
  const Vec3 rn = normalized(r), cn = normalized(c);
  if (std::abs(dot(rn, cn)) > 10 * kCosineTolerance) return std::nullopt;
  return Frame{rn, cn, normalized(cross(rn, cn))};
}

std::optional<Frame> checkOrientation(const std::vector<InstanceHeader>& in, IssueList& issues) {
  const auto missing = indicesWhere(in.size(), [&](size_t i) { return !in[i].orientation; });
  if (!missing.empty()) {
    issues.error("missing-orientation", "no (0020,0037) ImageOrientationPatient nor a fallback in " + nameList(in, missing));
    return std::nullopt;
  }
  const auto invalid = indicesWhere(in.size(), [&](size_t i) { return !frameOf(*in[i].orientation); });
  if (!invalid.empty()) {
    issues.error("invalid-orientation",
                 "ImageOrientationPatient is not two orthogonal unit vectors in " + nameList(in, invalid));
    return std::nullopt;
  }
  const Frame ref = *frameOf(*in.front().orientation);
  const auto differ = indicesWhere(in.size(), [&](size_t i) {
    const Frame f = *frameOf(*in[i].orientation);
    return norm(f.row - ref.row) > kCosineTolerance || norm(f.column - ref.column) > kCosineTolerance;
  });
  if (!differ.empty()) {
    issues.error("mixed-orientation", "ImageOrientationPatient differs from " + describeInstance(in.front()) + " in " +
                                          nameList(in, differ));
    return std::nullopt;
  }
  return ref;
}

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Positions of every instance, or nullopt (with an Error issue). When no instance has a
// position but all have SliceLocation, positions lie on the normal through the patient
// origin: the in-plane offset is unknown, and the warning says so.
std::optional<std::vector<Vec3>> slicePositions(const std::vector<InstanceHeader>& in, const Frame& frame,
                                                IssueList& issues) {
  const auto missing = indicesWhere(in.size(), [&](size_t i) { return !in[i].position; });
  std::vector<Vec3> out(in.size());
  if (missing.size() == in.size()) {
    const auto noLocation = indicesWhere(in.size(), [&](size_t i) {
      return !in[i].sliceLocation || !std::isfinite(*in[i].sliceLocation);
    });
    if (!noLocation.empty()) {
      issues.error("missing-position", "no (0020,0032) ImagePositionPatient in any instance, and no SliceLocation in " +
                                           nameList(in, noLocation));
      return std::nullopt;
    }
    for (size_t i = 0; i < in.size(); ++i) out[i] = frame.normal * *in[i].sliceLocation;
    issues.warning("position-from-slice-location",
                   "no instance has ImagePositionPatient: slices placed along the normal by (0020,1041) SliceLocation; "
                   "the in-plane origin is unknown (0 assumed)");
    return out;
  }
  if (!missing.empty()) {
    issues.error("missing-position", "no (0020,0032) ImagePositionPatient in " + nameList(in, missing));
    return std::nullopt;
  }
  const auto invalid = indicesWhere(in.size(), [&](size_t i) { return !finite(*in[i].position); });
  if (!invalid.empty()) {
    issues.error("invalid-position", "non-finite ImagePositionPatient in " + nameList(in, invalid));
    return std::nullopt;
  }
  const auto fromLocation = indicesWhere(in.size(), [&](size_t i) { return in[i].positionSource == GeometrySource::SliceLocation; });
  if (!fromLocation.empty())
    issues.warning("position-from-slice-location", "position known only along the normal (from SliceLocation) in " +
                                                       nameList(in, fromLocation));
  for (size_t i = 0; i < in.size(); ++i) out[i] = *in[i].position;
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Largest distance of key[i] from the grid key[0] + index[i]·step (step fitted end to end).
struct GridFit {
  double step = 0, worst = 0;
  size_t worstAt = 0;
};
GridFit fitGrid(const std::vector<double>& keys, const std::vector<int>& index) {
  GridFit fit;
  fit.step = (keys.back() - keys.front()) / index.back();
  for (size_t i = 0; i < keys.size(); ++i) {
    const double residual = std::abs(keys[i] - keys.front() - index[i] * fit.step);
    if (residual > fit.worst) fit.worst = residual, fit.worstAt = i;
  }
  return fit;
}

struct Ordered {
  std::vector<size_t> order;  // indices into the instances
  std::vector<double> keys;   // dot(position, normal), ascending
};

Ordered sortAlongNormal(const std::vector<InstanceHeader>& in, const std::vector<Vec3>& positions, Vec3 normal) {
  Ordered o;
  o.order.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) o.order[i] = i;
  std::vector<double> key(in.size());
  for (size_t i = 0; i < in.size(); ++i) key[i] = dot(positions[i], normal);
  // Ties (duplicates) are broken by InstanceNumber then file name so that the kept one is predictable.
  std::stable_sort(o.order.begin(), o.order.end(), [&](size_t a, size_t b) {
    if (key[a] != key[b]) return key[a] < key[b];
    if (in[a].instanceNumber != in[b].instanceNumber) return in[a].instanceNumber < in[b].instanceNumber;
    return describeInstance(in[a]) < describeInstance(in[b]);
  });
  for (size_t i : o.order) o.keys.push_back(key[i]);
  return o;
}

// Keeps the first of each group of slices at the same position when the others have the
// same pixels (the same image received twice); different pixels there is an error.
void dropDuplicates(const std::vector<InstanceHeader>& in, Ordered& o, const SamePixels& samePixels, IssueList& issues) {
  Ordered kept;
  for (size_t n = 0; n < o.order.size(); ++n) {
    if (kept.order.empty() || o.keys[n] - kept.keys.back() >= kSamePositionMm) {
      kept.order.push_back(o.order[n]);
      kept.keys.push_back(o.keys[n]);
      continue;
    }
    const InstanceHeader& a = in[kept.order.back()];
    const InstanceHeader& b = in[o.order[n]];
    const bool sameImage = (!a.sopInstanceUid.empty() && a.sopInstanceUid == b.sopInstanceUid && a.frame == b.frame) ||
                           (samePixels && samePixels(kept.order.back(), o.order[n]));
    const std::string where = describeInstance(a) + " and " + describeInstance(b) + " are both at " + mm(o.keys[n]) +
                              " mm along the normal";
    if (sameImage)
      issues.warning("duplicate-position", where + " with identical pixels: " + describeInstance(b) + " ignored");
    else
      issues.error("duplicate-position", where + " with different pixels");
  }
  o = std::move(kept);
}

// Volume slice index of each ordered slice; fills the spacing along the normal.
std::optional<std::vector<int>> sliceGrid(const std::vector<InstanceHeader>& in, const Ordered& o,
                                          const SliceOrderingOptions& options, double& keyStep, IssueList& issues) {
  const size_t m = o.keys.size();
  std::vector<double> steps;
  for (size_t i = 0; i + 1 < m; ++i) steps.push_back(o.keys[i + 1] - o.keys[i]);
  const double typical = median(steps);
  const double tol = options.unevenTolerance;
  auto name = [&](size_t n) { return describeInstance(in[o.order[n]]); };

  std::vector<int> uniform(m);
  for (size_t i = 0; i < m; ++i) uniform[i] = static_cast<int>(i);
  const GridFit fit = fitGrid(o.keys, uniform);
  if (fit.worst <= tol * fit.step) {
    keyStep = fit.step;
    if (fit.worst > kExactGridFraction * fit.step)
      issues.warning("uneven-spacing", "slice steps " + mm(*std::min_element(steps.begin(), steps.end())) + "–" +
                                           mm(*std::max_element(steps.begin(), steps.end())) + " mm; the mean " +
                                           mm(fit.step) + " mm is used, worst slice " + name(fit.worstAt) + " off by " +
                                           mm(fit.worst) + " mm");
    return uniform;
  }

  // Missing slices: every step a whole number of typical steps.
  std::vector<int> index{0};
  bool wholeSteps = true;
  for (double s : steps) {
    const double ratio = s / typical;
    const long whole = std::lround(ratio);
    if (whole < 1 || std::abs(ratio - static_cast<double>(whole)) > tol || whole > 100000) {
      wholeSteps = false;
      break;
    }
    index.push_back(index.back() + static_cast<int>(whole));
  }
  if (wholeSteps) {
    const GridFit gapFit = fitGrid(o.keys, index);
    if (gapFit.worst <= tol * gapFit.step) {
      std::string gaps;
      int missingCount = 0;
      for (size_t i = 0; i + 1 < m; ++i) {
        const int count = index[i + 1] - index[i] - 1;
        if (count == 0) continue;
        missingCount += count;
        if (!gaps.empty()) gaps += "; ";
        gaps += std::to_string(count) + " between " + name(i) + " (" + mm(o.keys[i]) + " mm) and " + name(i + 1) + " (" +
                mm(o.keys[i + 1]) + " mm)";
      }
      const std::string message = std::to_string(missingCount) + " slice(s) missing at step " + mm(gapFit.step) +
                                  " mm: " + gaps;
      keyStep = gapFit.step;
      if (options.allowMissingSlices) {
        issues.warning("missing-slices", message + " (filled by linear interpolation)");
        return index;
      }
      issues.error("missing-slices", message);
      return std::nullopt;
    }
  }

  const auto lo = static_cast<size_t>(std::min_element(steps.begin(), steps.end()) - steps.begin());
  const auto hi = static_cast<size_t>(std::max_element(steps.begin(), steps.end()) - steps.begin());
  issues.error("uneven-spacing", "slice steps along the normal range from " + mm(steps[lo]) + " mm (between " + name(lo) +
                                     " and " + name(lo + 1) + ") to " + mm(steps[hi]) + " mm (between " + name(hi) +
                                     " and " + name(hi + 1) + "), median " + mm(typical) +
                                     " mm: no uniform grid fits within " + mm(tol * 100) + "% of a step");
  return std::nullopt;
}

std::string thicknessList(const std::vector<InstanceHeader>& in) {
  std::vector<double> values;
  for (const auto& h : in)
    if (h.sliceThickness && std::find(values.begin(), values.end(), *h.sliceThickness) == values.end())
      values.push_back(*h.sliceThickness);
  std::sort(values.begin(), values.end());
  std::string s;
  for (double v : values) s += (s.empty() ? "" : ", ") + mm(v);
  return values.size() > 1 ? s : "";
}

}  // namespace

bool SliceOrdering::ok() const {
  return std::none_of(issues.begin(), issues.end(), [](const SeriesIssue& i) { return i.severity == Severity::Error; });
}

std::string describeInstance(const InstanceHeader& instance) {
  std::string s = !instance.fileName.empty() ? instance.fileName
                  : !instance.sopInstanceUid.empty() ? instance.sopInstanceUid
                                                     : std::string("(unnamed instance)");
  if (instance.frame > 0) s += " frame " + std::to_string(instance.frame);
  return s;
}

std::map<std::string, std::vector<size_t>> groupBySeries(const std::vector<std::string>& seriesUids) {
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i = 0; i < seriesUids.size(); ++i) groups[seriesUids[i]].push_back(i);
  return groups;
}

SliceOrdering orderSlices(const std::vector<InstanceHeader>& in, const SliceOrderingOptions& options,
                          const SamePixels& samePixels) {
  SliceOrdering result;
  IssueList issues;
  if (in.empty()) {
    result.issues.push_back({Severity::Error, "no-instances", "no instance to assemble"});
    return result;
  }
  checkSize(in, issues);
  checkEncoding(in, issues);
  checkPixelSpacing(in, issues);
  const auto frame = checkOrientation(in, issues);
  const auto positions = frame ? slicePositions(in, *frame, issues) : std::nullopt;
  if (issues.hasError() || !positions) {
    result.issues = std::move(issues.issues);
    return result;
  }

  Ordered o = sortAlongNormal(in, *positions, frame->normal);
  dropDuplicates(in, o, samePixels, issues);
  if (const std::string t = thicknessList(in); !t.empty())
    issues.warning("mixed-slice-thickness", "SliceThickness values " + t + " mm in one series");

  SeriesGeometry& g = result.geometry;
  const auto& first = in[o.order.front()];
  g.size = {first.pixel.columns, first.pixel.rows, 0};
  g.spacing = {(*first.pixelSpacing)[1], (*first.pixelSpacing)[0], 0};
  g.origin = (*positions)[o.order.front()];
  g.axes = {frame->row, frame->column, frame->normal};

  if (o.order.size() == 1) {
    result.sliceIndex = {0};
    g.size[2] = 1;
    if (first.sliceThickness && std::isfinite(*first.sliceThickness) && *first.sliceThickness > 0) {
      g.spacing.z = *first.sliceThickness;
      issues.warning("single-slice", "one slice: spacing along k taken from SliceThickness " + mm(g.spacing.z) + " mm");
    } else {
      g.spacing.z = 1.0;
      issues.warning("single-slice", "one slice without SliceThickness: spacing along k of 1 mm assumed");
    }
  } else {
    // With gantry tilt the stack is sheared: k follows the positions, not the normal.
    const Vec3 stack = normalized((*positions)[o.order.back()] - g.origin);
    const double cosTilt = std::clamp(dot(stack, frame->normal), -1.0, 1.0);
    const double tilt = std::acos(cosTilt) * 180.0 / std::numbers::pi;
    g.gantryTilt = 0.0;
    if (tilt > kTiltDegrees) {
      g.gantryTilt = tilt;
      g.axes[2] = stack;
      const std::string tag = first.gantryTilt ? " (GantryDetectorTilt " + mm(*first.gantryTilt) + "°)" : "";
      issues.warning("gantry-tilt", "slices are stacked " + mm(tilt) + "° from the image normal" + tag +
                                        ": the volume's k axis follows the slice positions");
    }
    double keyStep = 0;
    if (auto index = sliceGrid(in, o, options, keyStep, issues)) {
      result.sliceIndex = std::move(*index);
      g.size[2] = result.sliceIndex.back() + 1;
      g.spacing.z = tilt > kTiltDegrees ? keyStep / cosTilt : keyStep;
    }
    // Every position must lie on the stack line, or no single k axis describes the slices.
    const double limit = kCollinearPixels * std::min(g.spacing.x, g.spacing.y);
    std::vector<size_t> off;
    for (size_t n = 0; n < o.order.size(); ++n) {
      const Vec3 v = (*positions)[o.order[n]] - g.origin;
      if (norm(v - g.axes[2] * dot(v, g.axes[2])) > limit) off.push_back(o.order[n]);
    }
    if (!off.empty())
      issues.error("non-collinear-positions", "positions off the line from the first to the last slice by more than half a pixel in " +
                                                  nameList(in, off) + " (varying gantry tilt or shifted slices)");
  }
  result.order = std::move(o.order);
  result.issues = std::move(issues.issues);
  g.valid = result.ok();
  if (!g.valid) result.sliceIndex.clear();
  return result;
}

}  // namespace divitor::dicom
