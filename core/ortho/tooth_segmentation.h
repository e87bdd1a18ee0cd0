#pragma once
// Teeth by numbered grid: one closed mesh per FDI tooth of an arch, in
// place (the arch's patient frame), and all of them as one labelled model.
//
//   volume ─▶ plaster threshold ─▶ cast levels (base slab, crown side, reference slice)
//          ─▶ grid: the key images given, or the automatic proposal (tooth_grid_proposal.h)
//          ─▶ predicted cells on every slice (tooth_grid.h) ─▶ per-voxel tooth labels from the
//             tips down to the base face (tooth_labelling.h)
//          ─▶ each tooth's voxels (the rest set to air) ─▶ surfaceFromVolume ─▶ ToothMesh
#include <optional>
#include <vector>

#include "core/batch/arch.h"
#include "core/batch/render_batch.h"
#include "core/image/volume.h"
#include "core/mesh/mesh.h"
#include "core/ortho/cast_levels.h"
#include "core/ortho/tooth_grid_proposal.h"
#include "core/ortho/tooth_labelling.h"
#include "core/ortho/tooth_mesh.h"

namespace divitor::ortho {

struct TeethOptions {
  std::optional<double> thresholdHu;  // plaster = HU >= ceil(threshold); nullopt: from the histogram
  CastLevelOptions levels;
  GridProposalOptions proposal;
  LabellingOptions labelling;
  int threads = 0;  // teeth reconstructed in parallel; 0 = hardware concurrency
};

struct ToothSummary {
  int fdi = 0;
  size_t voxels = 0, triangles = 0;
  bool closed = false;               // the mesh is closed and manifold (core/mesh/validation.h)
  int firstSlice = -1, lastSlice = -1;  // the slices its mask spans
  int faceSlice = -1;                // where its base face (gingival level) was found
  bool reanchored = false;           // its cell followed the plaster out of the predicted cell
};

struct TeethResult {
  std::vector<ToothMesh> teeth;        // one per tooth found, increasing FDI
  std::vector<ToothSummary> summary;   // parallel to teeth
  std::vector<int> missing;            // FDI numbers of the grid with no plaster in their cells
  Mesh model;                          // every tooth, labels = FDI per vertex
  std::vector<batch::KeyImage> grid;   // the key images used: the given ones, or the proposal
  bool proposed = false;               // the grid is the automatic proposal
  double plasterHu = 0;                // the integer threshold used (plaster = HU >= it)
  CastLevels levels;
  double labelSeconds = 0, meshSeconds = 0;
};

// @pre jaw is Maxillary or Mandible; volume as from dicom::loadVolume (at least 3 slices).
// grid: key images of any role (those of `jaw` are used); none of `jaw`: the automatic
// proposal is used and returned in TeethResult::grid.
// @throws BadInput naming the key image and cell (validateToothGrid), the proposal's or the
//   cast's problem (no plaster, no crowns beyond the base, no arch, more than 8 teeth on a
//   side), or "no tooth found" when no cell holds plaster; Unsupported for jaw Both.
TeethResult segmentTeeth(const Volume& volume, batch::Arch jaw, const std::vector<batch::KeyImage>& grid,
                         const TeethOptions& options = {});

// The closed mesh's volume centroid (divergence
// theorem over its triangles); the vertex mean when the enclosed volume is ~0.
Vec3 meshCentroid(const Mesh& mesh);

}  // namespace divitor::ortho
