#include "core/render/model_views.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error/error.h"
#include "core/mesh/stl.h"
#include "core/ortho/section_contacts.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

std::string text(Vec3 v) { return std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z); }

}  // namespace

Plane midSagittalPlane(const Mesh& mesh) {
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (const auto& v : mesh.vertices) {
    lo = std::min(lo, v.x);
    hi = std::max(hi, v.x);
  }
  return Plane{{0.5 * (lo + hi), 0, 0}, {-1, 0, 0}};
}

ViewDirection viewOfCut(const Plane& plane) {
  const Vec3 look = normalized(plane.normal) * -1.0;
  const bool horizontal = std::abs(look.z) > 0.9;
  return {look, horizontal ? Vec3{0, -1, 0} : Vec3{0, 0, 1}};
}

Mesh writeCut(const Mesh& mesh, const Plane& plane, bool closed, const std::string& name, const fs::path& outDir,
              pugi::xml_node cuts, std::vector<std::string>& files) {
  std::string capFailure;
  PlaneCut cut;
  try {
    cut = cutByPlane(mesh, plane, closed);
  } catch (const Error& e) {
    if (!closed) throw;
    capFailure = e.what();
    cut = cutByPlane(mesh, plane, false);
  }
  const bool capped = closed && capFailure.empty();
  const std::string file = "cuts/" + name + ".stl";
  writeStl(cut.kept, outDir / file);
  files.push_back(file);
  auto node = cuts.append_child("cut");
  node.append_attribute("name") = name.c_str();
  node.append_attribute("file") = file.c_str();
  node.append_attribute("point") = text(plane.point).c_str();
  node.append_attribute("normal") = text(plane.normal).c_str();
  node.append_attribute("capped") = capped;
  if (!capFailure.empty()) node.append_attribute("cap-failure") = capFailure.c_str();
  for (const auto& s : cut.sections) {
    auto sec = node.append_child("section");
    sec.append_attribute("length-mm") = s.length;
    sec.append_attribute("closed") = s.closed;
    sec.append_attribute("points") = static_cast<unsigned long long>(s.points.size());
  }
  return std::move(cut.kept);
}

void appendSectionContacts(pugi::xml_node cut, const Mesh& maxillary, const Mesh& mandible, const Plane& plane,
                           double toleranceMm) {
  const auto c = ortho::findSectionContacts(cutByPlane(maxillary, plane, false).sections,
                                            cutByPlane(mandible, plane, false).sections, toleranceMm);
  auto node = cut.append_child("contacts");
  node.append_attribute("tolerance-mm") = toleranceMm;
  node.append_attribute("count") = static_cast<unsigned long long>(c.contacts.size());
  for (const auto& x : c.contacts) {
    auto n = node.append_child("contact");
    n.append_attribute("distance-mm") = x.distance;
    n.append_attribute("length-mm") = x.length;
    n.append_attribute("maxillary") = text(x.maxillaryPoint).c_str();
    n.append_attribute("mandible") = text(x.mandiblePoint).c_str();
  }
  if (std::isfinite(c.closest.distance)) {
    auto n = node.append_child("closest");
    n.append_attribute("distance-mm") = c.closest.distance;
    n.append_attribute("maxillary") = text(c.closest.maxillaryPoint).c_str();
    n.append_attribute("mandible") = text(c.closest.mandiblePoint).c_str();
  }
}

void writeSnapshots(const Mesh& mesh, const std::vector<StandardView>& views, const std::string& name, const std::string& exam,
                    const fs::path& outDir, std::vector<std::string>& files) {
  for (const auto view : views) {
    SnapshotOptions o;
    o.label = exam + " " + name;
    const Snapshot s = renderSnapshot(mesh, standardView(view), o);
    const std::string file = "snapshots/" + name + "-" + standardViewName(view) + ".png";
    writePng(s.image, outDir / file);
    files.push_back(file);
  }
}

}  // namespace divitor::render
