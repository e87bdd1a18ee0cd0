#include "core/render/model_views.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"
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

WrittenCut writeCut(const Mesh& mesh, const Plane& plane, bool closed, const std::string& name, const fs::path& outDir,
                    std::vector<std::string>& files) {
  WrittenCut out;
  CutRecord& r = out.record;
  PlaneCut cut;
  try {
    cut = cutByPlane(mesh, plane, closed);
  } catch (const Error& e) {
    if (!closed) throw;
    r.capFailure = e.what();
    cut = cutByPlane(mesh, plane, false);
  }
  r.name = name;
  r.file = "cuts/" + name + ".stl";
  r.plane = plane;
  r.capped = closed && r.capFailure.empty();
  for (const auto& s : cut.sections) r.sections.push_back({s.length, s.closed, s.points.size()});
  writeStl(cut.kept, outDir / r.file);
  files.push_back(r.file);
  out.kept = std::move(cut.kept);
  return out;
}

void addSectionContacts(CutRecord& cut, const Mesh& maxillary, const Mesh& mandible, double toleranceMm) {
  cut.contacts = ortho::findSectionContacts(cutByPlane(maxillary, cut.plane, false).sections,
                                            cutByPlane(mandible, cut.plane, false).sections, toleranceMm);
  cut.contactToleranceMm = toleranceMm;
}

void writeCutsXml(const std::vector<CutRecord>& cuts, const std::string& exam, const fs::path& path) {
  pugi::xml_document doc;
  auto root = doc.append_child("cuts");
  root.append_attribute("exam") = exam.c_str();
  for (const CutRecord& r : cuts) {
    auto node = root.append_child("cut");
    node.append_attribute("name") = r.name.c_str();
    node.append_attribute("file") = r.file.c_str();
    node.append_attribute("point") = text(r.plane.point).c_str();
    node.append_attribute("normal") = text(r.plane.normal).c_str();
    node.append_attribute("capped") = r.capped;
    if (!r.capFailure.empty()) node.append_attribute("cap-failure") = r.capFailure.c_str();
    for (const auto& s : r.sections) {
      auto sec = node.append_child("section");
      sec.append_attribute("length-mm") = s.lengthMm;
      sec.append_attribute("closed") = s.closed;
      sec.append_attribute("points") = static_cast<unsigned long long>(s.points);
    }
    if (!r.contacts) continue;
    const ortho::SectionContacts& c = *r.contacts;
    auto contacts = node.append_child("contacts");
    contacts.append_attribute("tolerance-mm") = r.contactToleranceMm;
    contacts.append_attribute("count") = static_cast<unsigned long long>(c.contacts.size());
    for (const auto& x : c.contacts) {
      auto n = contacts.append_child("contact");
      n.append_attribute("distance-mm") = x.distance;
      n.append_attribute("length-mm") = x.length;
      n.append_attribute("maxillary") = text(x.maxillaryPoint).c_str();
      n.append_attribute("mandible") = text(x.mandiblePoint).c_str();
    }
    if (std::isfinite(c.closest.distance)) {
      auto n = contacts.append_child("closest");
      n.append_attribute("distance-mm") = c.closest.distance;
      n.append_attribute("maxillary") = text(c.closest.maxillaryPoint).c_str();
      n.append_attribute("mandible") = text(c.closest.mandiblePoint).c_str();
    }
  }
  std::ostringstream xml;
  doc.save(xml, "  ");
  batch::writeFileAtomically(path, xml.str());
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
