#pragma once
// Oracle teeth for the measurement tests, each phantom crown alone (no neighbour, no base)
// and cut at the base face, in the cast's patient frame, so that the measurement error is
// scored apart from the segmentation's:
//   Analytic: marching tetrahedra over the crown's analytic inside test (union of its
//     solids, above the face), every vertex bisected onto the true surface;
//   Reconstructed: voxelised noise-free, cut at the face with a partial-volume ramp and
//     rebuilt by the project's surface core (surfaceFromVolume): adds its slice error.
#include <vector>

#include "core/ortho/tooth_mesh.h"
#include "core/phantom/exam_layout.h"

namespace divitor::testing {

struct OracleArch {
  phantom::Jaw jaw = phantom::Jaw::Maxillary;
  phantom::RigidTransform toPatient;       // the cast's occlusal frame → patient
  std::vector<phantom::ToothModel> truth;  // the analytic teeth (occlusal frame)
  std::vector<ortho::ToothMesh> teeth;     // their meshes (patient frame)

  const phantom::ToothModel& tooth(int fdi) const;
  Vec3 patient(Vec3 occlusal) const { return toPatient.apply(occlusal); }
  Vec3 crownDirection() const;  // patient frame, unit
};

phantom::ExamLayout phantomLayout(phantom::ExamMode mode, phantom::Jaw jaw, double tiltX = 0, double tiltY = 0,
                                  uint64_t seed = 1);

enum class OracleMesh { Analytic, Reconstructed };

// Pre: layout holds a cast of `jaw`. spacing: the grid or voxel size (mm).
OracleArch oracleArch(const phantom::ExamLayout& layout, phantom::Jaw jaw, double spacing = 0.2,
                      OracleMesh kind = OracleMesh::Analytic);

// The teeth without the listed FDI numbers.
std::vector<ortho::ToothMesh> withoutTeeth(const std::vector<ortho::ToothMesh>& teeth, std::vector<int> fdis);

}  // namespace divitor::testing
