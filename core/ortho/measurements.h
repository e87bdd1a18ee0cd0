#pragma once
// Orthodontic measurements of segmented teeth (README "Measurements" defines each one):
// per tooth mesiodistal width, vestibulolingual width and crown height; per arch
// inter-canine width, inter-molar width and arch length; per exam the Bolton overall
// and anterior ratios. Every value carries the landmarks it was taken between; a value
// whose teeth are missing is absent with the reason, never estimated.
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"
#include "core/ortho/occlusal_frame.h"
#include "core/ortho/tooth_landmarks.h"
#include "core/ortho/tooth_mesh.h"

namespace divitor::ortho {

struct Landmark {
  std::string name;  // e.g. "mesial-contact", "canine-cusp-tip", "contact" (see README)
  int fdi = 0;       // the tooth it lies on
  int otherFdi = 0;  // a contact between two teeth ("contact"): the second tooth, else 0
  Vec3 position;     // the arch's frame (that of the tooth meshes), mm
};

struct Measurement {
  std::string name;  // mesiodistal-width | vestibulolingual-width | crown-height | inter-canine-width |
                     // inter-molar-width | arch-length | bolton-overall | bolton-anterior
  std::string arch;  // "maxillary" | "mandible" | "both" (Bolton)
  int fdi = 0;       // per-tooth values; 0 for arch and exam values
  std::string unit;  // "mm" | "%"
  std::optional<double> value;  // nullopt: absent, absentReason says why
  std::string absentReason;
  std::vector<Landmark> landmarks;  // what it was taken between

  bool present() const { return value.has_value(); }
};

// The plane the measurements are taken parallel to (README "Measurements", Frame).
enum class MeasureFrame {
  CuspTips,  // the occlusal plane through the cusps (cusp_plane.h); the gum line when the tips span no plane
  GumLine,   // the plane through the crowns' cervical cuts (fitOcclusalAxis)
};

struct MeasureOptions {
  // Occlusal axis in the teeth' frame, either sign ((0, 0, 1) for teeth already moved into
  // the occlusion frame), used as it is; absent: fitted to the teeth in `frame`.
  std::optional<Vec3> occlusalAxis;
  std::string where = "measurements";  // names the input in error messages
  MeasureFrame frame = MeasureFrame::CuspTips;
};

struct ArchMeasurements {
  batch::Arch arch = batch::Arch::Maxillary;
  OcclusalAxis axis;                       // the frame measured in
  std::optional<OcclusalAxis> alternative;  // the other fitted frame (gum line | cusp tips), reported; absent when given
  double alternativeLeanDeg = 0;            // the angle between the two axes
  std::vector<ToothLandmarks> teeth;  // arch order: from quadrant 1 (4) distal to mesial, then 2 (3) mesial to distal
  std::vector<Measurement> values;    // per tooth (in the order of teeth), then the arch's

  const Measurement* find(const std::string& name, int fdi = 0) const;
  const ToothLandmarks* tooth(int fdi) const;
};

struct ExamMeasurements {
  std::optional<ArchMeasurements> maxillary, mandible;
  std::vector<Measurement> bolton;  // overall, anterior: absent unless both arches hold the teeth

  // Searches both arches and the Bolton values.
  const Measurement* find(const std::string& name, int fdi = 0) const;
};

// A usable tooth for `arch`: FDI quadrant of that jaw and position 1..8, a mesh with at
// least 4 triangles, indices in range, finite coordinates, 0.5..30 mm across.
// @throws BadInput "where: ..." naming the tooth.
void checkToothMesh(const ToothMesh& tooth, batch::Arch arch, const std::string& where);

// Pre: arch is Maxillary or Mandible. @throws BadInput (options.where) for no teeth, a
// tooth twice, a tooth of the other jaw or an unusable mesh (checkToothMesh).
ArchMeasurements measureArch(const std::vector<ToothMesh>& teeth, batch::Arch arch, const MeasureOptions& options = {});

// The Bolton ratios from both arches' mesiodistal widths; either arch may be absent.
// @throws BadInput when an arch's measurements are of the other jaw.
ExamMeasurements measureExam(std::optional<ArchMeasurements> maxillary, std::optional<ArchMeasurements> mandible);

}  // namespace divitor::ortho
