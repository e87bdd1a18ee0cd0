#pragma once
// The pictures and cuts the pipeline makes of a model: its mid-sagittal cut (capped when
// the model is closed) recorded in cuts.xml, and the standard snapshot views.
#include <filesystem>
#include <string>
#include <vector>

#include <pugixml.hpp>

#include "core/mesh/mesh.h"
#include "core/mesh/plane_cut.h"
#include "core/mesh/snapshot.h"

namespace divitor::render {

// The plane x = centre of the mesh's extent, the patient's right half cut away (normal −x).
Plane midSagittalPlane(const Mesh& mesh);

// The view of a cut's face: from the side cut away, looking at the kept part (against the
// plane's normal), superior up (anterior up when the plane is horizontal).
ViewDirection viewOfCut(const Plane& plane);

// Cuts `mesh` by `plane`, writes cuts/<name>.stl and appends a <cut> to `cuts` with each
// section's length and closedness. A closed mesh is capped; when the cap cannot be
// triangulated (sections that touch where the surface self-intersects) the cut is written
// open with the reason. Returns the kept part.
Mesh writeCut(const Mesh& mesh, const Plane& plane, bool closed, const std::string& name, const std::filesystem::path& outDir,
              pugi::xml_node cuts, std::vector<std::string>& files);

// Appends to a <cut> node the contacts of the maxillary's and the mandible's sections in
// its plane (ortho/section_contacts.h): each within `toleranceMm`, and the closest approach.
void appendSectionContacts(pugi::xml_node cut, const Mesh& maxillary, const Mesh& mandible, const Plane& plane,
                           double toleranceMm);

// snapshots/<name>-<view>.png for each view, labelled "<exam> <name>".
void writeSnapshots(const Mesh& mesh, const std::vector<StandardView>& views, const std::string& name,
                    const std::string& exam, const std::filesystem::path& outDir, std::vector<std::string>& files);

}  // namespace divitor::render
