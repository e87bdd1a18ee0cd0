#pragma once
// `divitor phantom --crowns DIR`: a CT exam of plaster casts built from real tooth crowns
// (crown_cast.h), placed in the scanner as the analytic phantom is (exam_layout.h's
// formula: p_P = Rt·(p_O + d − c) + (shiftX, shiftY, 100), d = (0, 0, −gap) for the
// mandible of a pair) and voxelised by mesh_voxeliser.h. Writes, as phantom_writer.h:
//   OUT/<maxillary|mandible>/CT0001.dcm ...  (axial, square pixels, own slice spacing)
//   OUT/ground-truth.json                    (model "real-crowns"; README "Phantom")
//   OUT/true-surface.ply | OUT/<jaw>-true-surface.ply
// No needle marks: the two arches of a crowns folder are not in occlusion.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/dicom/instance_writer.h"
#include "core/phantom/crown_cast.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/mesh_voxeliser.h"

namespace divitor::phantom {

struct CrownPhantomRequest {
  std::filesystem::path crowns, out;
  bool pair = false;          // both arches, one series each; else `jaw` only
  Jaw jaw = Jaw::Maxillary;
  CrownCastOptions cast;
  int size = 256;             // rows = columns
  double pixelSpacing = 0.4;  // mm
  double sliceSpacing = 0;    // mm; 0: the pixel spacing
  int slices = 0;             // 0: enough to cover the cast
  double tiltX = 0, tiltY = 0, shiftX = 0, shiftY = 0;
  double gap = 15;            // mm between the two occlusal planes as scanned (pair)
  uint64_t seed = 1;
  double noiseSigma = 25;     // HU
  double blurSigma = 0;       // mm
  int rays = 16;              // per voxel
  double surfaceSpacing = 0.2;
  int threads = 0;
  dicom::WriteSyntax syntax = dicom::WriteSyntax::ExplicitLittle;
  bool acrNema = false;

  double effectiveSliceSpacing() const { return sliceSpacing > 0 ? sliceSpacing : pixelSpacing; }
  // Throws Usage naming the option out of range.
  void validate() const;
  std::string canonical() const;  // the UIDs hash it with the seed
};

struct PlacedCrownCast {
  CrownCast cast;
  RigidTransform toPatient;  // O → patient
  std::string folder;        // maxillary | mandible
  AxialGrid grid;
  bool coversCast = true;
  std::string seriesUid;
  int number = 1;
};

struct CrownExam {
  CrownPhantomRequest request;
  RigidTransform tilt;
  Vec3 boxCentre{};
  std::vector<PlacedCrownCast> casts;  // maxillary first
  std::string studyUid, frameOfReferenceUid, patientId, accessionNumber;
};

// Builds the casts and their series' grids. Throws Usage (options, field of view, casts
// overlapping as scanned), BadInput (the crowns).
CrownExam layoutCrownExam(const CrownPhantomRequest& request);

struct CrownPhantomReport {
  std::vector<std::filesystem::path> seriesFolders;
  std::vector<std::string> warnings;
  double buildSeconds = 0, voxeliseSeconds = 0, writeSeconds = 0, surfaceSeconds = 0;
  size_t files = 0, unbalancedRays = 0;
};

CrownPhantomReport writeCrownPhantom(const CrownPhantomRequest& request);

// The ground-truth document (exposed for tests).
std::string crownGroundTruthJson(const CrownExam& exam, const std::map<Jaw, std::string>& surfaceFiles,
                                 const std::map<Jaw, size_t>& surfacePoints);

// The cast's true surface in O: points about `step` mm apart on every solid's surface
// that are not inside another solid, with outward normals.
std::vector<SurfacePoint> crownCastSurface(const CrownCast& cast, double step);

}  // namespace divitor::phantom
