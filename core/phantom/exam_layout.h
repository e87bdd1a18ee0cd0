#pragma once
// How the lab scans a plaster: both casts in a box, in occlusion, then pulled apart
// along the box's axis by `gap`; the box lies on the bed with an optional slope (tilt)
// and off the field-of-view centre (shift). Frames (all mm, right-handed):
//   occlusal frame O: x patient left, y posterior, z superior; occlusal plane z = 0,
//     maxillary cast above (base face z = +9.5), mandible below (face z = -9.5); the
//     casts as they meet in occlusion, their needle tips coinciding at z = 0.
//   patient frame P: DICOM LPS of the written series (ImagePositionPatient).
//   A cast's point p_O is scanned at p_P = Rt·F·(p_O + d_cast - c) + (shiftX, shiftY, kTableZ)
//     with Rt = RigidTransform::tilt(tiltX, tiltY), d_maxillary = 0, d_mandible = (0, 0, -gap),
//     c the centre of the casts' box in O as scanned (so with no shift the box is centred
//     in the field of view), F the identity, or with variation.maxillaryBelow the box turned
//     the other way round on the bed (180° about patient y, the face it lies on unchanged:
//     maxillary at the lower z, x reversed).
#include <cstdint>
#include <string>
#include <vector>

#include "core/phantom/cast_variation.h"
#include "core/phantom/plaster_cast.h"
#include "core/phantom/rigid_transform.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {

enum class ExamMode {
  SingleJaw,     // one cast, one series
  Pair,          // both casts, one series each (maxillary, mandible) of one study
  SingleSeries,  // both casts in one series
};

struct ExamOptions {
  ExamMode mode = ExamMode::SingleJaw;
  Jaw jaw = Jaw::Maxillary;  // SingleJaw only
  int size = 256;            // rows = columns: 256 or 512
  int slices = 0;            // 0: enough to cover the series' casts
  double spacing = 0;        // mm, in-plane; 0: 0.4 for size 256, 0.2 for 512
  double sliceSpacing = 0;   // mm between slices; 0: the in-plane spacing
  CastVariation variation;   // the cast family's parameters (default: the classic phantom)
  double tiltX = 0, tiltY = 0;  // degrees, |tilt| <= 10
  double shiftX = 0, shiftY = 0;  // mm
  double gap = 15;           // mm between the needle tips as scanned (Pair, SingleSeries)
  uint64_t seed = 1;

  double effectiveSpacing() const { return spacing > 0 ? spacing : (size == 512 ? 0.2 : 0.4); }
  double effectiveSliceSpacing() const { return sliceSpacing > 0 ? sliceSpacing : effectiveSpacing(); }
  // Throws Usage naming the option: size not 256/512, slices < 0 or > 2000, spacing or
  // slice spacing not in (0, 2], |tilt| > 10, |shift| > 50, gap not in [2, 100], a
  // variation out of its range (ridge 0..12, base 8..25 mm, lean 0..10°).
  void validate() const;
  // A canonical text of every option: the UIDs hash it with the seed.
  std::string canonical() const;
};

constexpr double kTableZ = 100.0;  // patient z of the box centre (mm)

struct SeriesPlan {
  std::string folder;       // maxillary | mandible | both
  std::string description;  // Maxillary | Mandible | Both jaws
  std::string arch;         // maxillary | mandible | both
  std::vector<Jaw> jaws;    // the casts the series is meant to show
  int number = 1;
  VoxelGrid grid;
  bool coversCasts = true;  // false: --slices too few to hold the whole cast(s)
  std::string seriesUid;
};

struct ExamLayout {
  ExamOptions options;
  RigidTransform tilt;                  // Rt
  RigidTransform flip;                  // F
  Vec3 boxCentre{};                     // c, in O
  std::vector<PlacedCast> casts;        // maxillary first when present
  std::vector<SeriesPlan> series;
  std::string studyUid, frameOfReferenceUid, patientId, accessionNumber;

  const PlacedCast* cast(Jaw jaw) const;
};

// Pre: options.validate() passed. Throws Usage when the casts do not fit the field of view.
ExamLayout layoutExam(const ExamOptions& options);

// The pair exam a variety draws, as `divitor phantom --pair --variety SEED` scans it: its
// cast, matrix size, spacings, bed tilt and seed (the scanner noise is the request's).
ExamOptions varietyExam(const Variety& v);

// "2.25." + a decimal hash of (seed, canonical options, role): deterministic, unique in practice.
std::string phantomUid(uint64_t seed, const std::string& canonicalOptions, const std::string& role);

}  // namespace divitor::phantom
