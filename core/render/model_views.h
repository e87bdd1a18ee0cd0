#pragma once
// The pictures and cuts the pipeline makes of a model: its mid-sagittal cut (capped when
// the model is closed) with a plain record of it for cuts.xml, and the standard snapshot views.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/mesh/plane_cut.h"
#include "core/mesh/snapshot.h"
#include "core/ortho/section_contacts.h"

namespace divitor::render {

// The plane x = centre of the mesh's extent, the patient's right half cut away (normal −x).
Plane midSagittalPlane(const Mesh& mesh);

// The view of a cut's face: from the side cut away, looking at the kept part (against the
// plane's normal), superior up (anterior up when the plane is horizontal).
ViewDirection viewOfCut(const Plane& plane);

// What cuts.xml says of one cut: its file, plane, whether it is capped (or why not), each
// section's length and closedness, and for the occluded model the arches' contacts.
struct CutRecord {
  struct Section {
    double lengthMm = 0;
    bool closed = false;
    size_t points = 0;
  };
  std::string name, file;
  Plane plane;
  bool capped = false;
  std::string capFailure;
  std::vector<Section> sections;
  std::optional<ortho::SectionContacts> contacts;
  double contactToleranceMm = 0;
};

struct WrittenCut {
  Mesh kept;  // the part of the mesh the plane keeps
  CutRecord record;
};

// Cuts `mesh` by `plane` and writes cuts/<name>.stl. A closed mesh is capped; when the cap
// cannot be triangulated (sections that touch where the surface self-intersects) the cut
// is written open with the reason.
WrittenCut writeCut(const Mesh& mesh, const Plane& plane, bool closed, const std::string& name,
                    const std::filesystem::path& outDir, std::vector<std::string>& files);

// The contacts of the maxillary's and the mandible's sections in the cut's plane
// (ortho/section_contacts.h): each within `toleranceMm`, and the closest approach.
void addSectionContacts(CutRecord& cut, const Mesh& maxillary, const Mesh& mandible, double toleranceMm);

// cuts/cuts.xml, atomically: <cuts exam="..."> with a <cut> per record.
void writeCutsXml(const std::vector<CutRecord>& cuts, const std::string& exam, const std::filesystem::path& path);

// snapshots/<name>-<view>.png for each view, labelled "<exam> <name>".
void writeSnapshots(const Mesh& mesh, const std::vector<StandardView>& views, const std::string& name,
                    const std::string& exam, const std::filesystem::path& outDir, std::vector<std::string>& files);

}  // namespace divitor::render
