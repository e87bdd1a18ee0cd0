#pragma once
// A plaster cast of one real arch: real tooth crowns (closed meshes, one per FDI tooth)
// standing on an alveolar ridge that follows the arch, on a horseshoe base. The plaster
// is the union of base, ridge and crowns (no boolean is computed: the voxeliser's
// winding number makes the union).
//
// Frames. The crowns' files (real-crowns-case0 and alike): mm, +y occlusal-vertical
// (patient superior), x patient left, +z anterior. The cast's occlusal frame O (as the
// analytic phantom's): x patient left, y posterior, z superior, the crowns' occlusal plane
// z = 0 (crowns below it on the maxillary, above it on the mandible). meshToOcclusal =
// levelling · (x, y, z) → (x, −z, y).
//
// Occlusal plane: least squares z = a·x + b·y + c through one cusp tip per tooth (incisors
// and canines: the crown's summit; premolars: the buccal cusp tip; molars: the mesiobuccal
// cusp tip; README "Measurements" defines each), the tips re-taken along the new normal
// and the plane refitted until it turns by less than 1e-4 degree; the arch is then rotated
// (least rotation) so that normal is ±z, and moved so the plane is z = 0.
//
// Gum line and ground truth. Tooth i's gum level is its lowest point along the crown axis
// plus `sink` (the crown's cervical end sunk into the ridge); the ridge's top there stands
// at it. Every figure of the ground truth is measured on the crown above its gum level
// (what a calliper reads on the cast), by the README's measurement definitions in the
// frame of the fitted occlusal plane.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/phantom/tooth_shapes.h"
#include "core/phantom/rigid_transform.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

struct CrownCastOptions {
  double baseThickness = 12;  // mm
  double ridgeHeight = 5;     // mm, from the base's top face to the mean gum level
  double sink = 1.0;          // mm of each crown's cervical end inside the ridge
  double ridgeMargin = 1.0;   // mm of ridge either side of a crown's cervical part
  double baseMargin = 3.0;    // mm of base either side of the ridge's foot
  double endExtension = 3.0;  // mm of base and ridge behind the last crowns

  // Throws Usage naming the option: base 2..40, ridge 0..20, sink 0..3, margins 0.2..10, extension 0..20.
  void validate() const;
};

struct CrownFile {
  int fdi = 0;
  std::filesystem::path path;
};

// Every *.obj|*.stl|*.ply in dir whose name holds "FDI=NN" (NN a permanent tooth), by FDI.
// Throws BadInput when dir is no folder, holds none, or holds a tooth twice.
std::vector<CrownFile> findCrownFiles(const std::filesystem::path& dir);

// The ground truth of one crown, in O (positions) unless said otherwise.
struct CrownTruth {
  int fdi = 0;
  std::string file;         // the crown's file name
  Mesh mesh;                // the whole crown, in O
  Mesh visible;             // the crown above its gum level, closed by its cut there, in O
  double gumLevel = 0;      // z of the gum line at the tooth (the ridge top)
  double mesiodistal = 0, vestibulolingual = 0, crownHeight = 0;
  Vec3 centre;              // footprint centre (mid extents along distal, buccal, crown)
  Vec3 mesialContact, distalContact, buccalPoint, lingualPoint, highestPoint, cervicalPoint;
  Vec3 cuspTip;             // the tip the occlusal plane is fitted through
  std::optional<Vec3> mesiobuccalCuspTip;  // molars
  std::optional<Vec3> buccalCuspTip;       // premolars
  Vec3 distal, buccal, crown;              // unit directions
};

struct OcclusalPlaneFit {
  Vec3 normalInMesh;        // the plane's crown-side normal in the crowns' file frame
  double leanFromMeshAxisDeg = 0;  // its angle from the files' +y / −y axis
  double rmsResidual = 0;   // mm, of the cusp tips from the plane
  double maxResidual = 0;
  int iterations = 0;
  double gumPlaneLeanDeg = 0;  // a plane fitted the same way through the teeth's lowest points leans this much
};

struct CrownCast {
  Jaw jaw = Jaw::Maxillary;
  double up = -1;                   // +1: the crowns point to +z in O (mandible), −1 (maxillary)
  RigidTransform meshToOcclusal;
  OcclusalPlaneFit plane;
  CrownCastOptions options;
  std::vector<CrownTruth> teeth;    // arch order: quadrant 1|4 distal to mesial, then 2|3 mesial to distal
  Mesh base, ridge;                 // closed, outward, in O
  double baseFaceZ = 0, baseBackZ = 0;  // O z of the base's top face (towards the crowns) and its back
  double archLengthOfPath = 0;      // mm along the base's centre line

  std::vector<const Mesh*> solids() const;  // base, ridge, then every crown
  Box3 bounds() const;
  const CrownTruth* tooth(int fdi) const;
};

// Reads the jaw's crowns of dir and builds the cast. Pre: options.validate() passed.
// Throws BadInput (naming the file) for an unreadable or open crown, fewer than 4 crowns of that jaw.
CrownCast buildCrownCast(const std::vector<CrownFile>& files, Jaw jaw, const CrownCastOptions& options);

// The sweep of a convex profile along a polyline (exposed for tests): ring k is profile
// point j at path[k] + across[k]·a_j + (0, 0, z_j) with (a_j, z_j) = profiles[k][j];
// closed by two fan caps, oriented outward. Pre: ≥ 2 rings, each the same count ≥ 3.
Mesh sweepProfile(const std::vector<Vec2>& path, const std::vector<Vec2>& across,
                  const std::vector<std::vector<Vec2>>& profiles);

// Signed volume of a closed mesh (positive when outward oriented).
double signedVolume(const Mesh& mesh);

}  // namespace divitor::phantom
