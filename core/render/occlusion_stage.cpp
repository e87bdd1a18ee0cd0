#include "core/render/occlusion_stage.h"

#include <sstream>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"

namespace divitor::render {

ortho::NeedleMark archReferenceMark(const ArchVolume& arch, const batch::ReferenceMarks& marks) {
  batch::ReferenceMarks own;
  own.detect = marks.detect;
  for (batch::ReferenceMark m : marks.manual) {
    if (m.role != arch.arch) continue;
    m.slice -= arch.firstSlice;
    if (m.slice < 0 || m.slice >= arch.volume.size[2])
      throwBadInput(arch.seriesDirectory.string(), "<reference-marks><mark role=" + std::string(batch::archName(m.role)) +
                                                       " slice=" + std::to_string(m.slice + arch.firstSlice) +
                                                       ">: the slice is not in the " + batch::archName(m.role) +
                                                       " cast's slices of the series");
    own.manual.push_back(m);
  }
  const auto found = ortho::seriesReferenceMarks(arch.volume, arch.arch, own, arch.seriesDirectory.string());
  if (found.size() != 1)
    throwBadInput(arch.seriesDirectory.string(), "expected one reference mark on the " + std::string(batch::archName(arch.arch)) +
                                                     " cast, found " + std::to_string(found.size()));
  return found.front();
}

namespace {

void appendVec(pugi::xml_node parent, const char* name, Vec3 v) {
  auto n = parent.append_child(name);
  n.append_attribute("x") = v.x;
  n.append_attribute("y") = v.y;
  n.append_attribute("z") = v.z;
}

void appendMark(pugi::xml_node parent, const ortho::NeedleMark& m) {
  auto n = parent.append_child("mark");
  n.append_attribute("role") = batch::archName(m.role);
  n.append_attribute("source") = m.manual ? "manual" : "detected";
  n.append_attribute("slice") = m.tipSlice();
  n.append_attribute("slice-fraction") = m.sliceIndex;
  n.append_attribute("column") = m.column;
  n.append_attribute("row") = m.row;
  appendVec(n, "tip-mm", m.tip);
}

void appendTransform(pugi::xml_node parent, const char* name, const Transform& t) {
  auto n = parent.append_child(name);
  std::ostringstream rows;
  rows.precision(12);
  for (int r = 0; r < 3; ++r) {
    if (r) rows << "; ";
    for (int c = 0; c < 4; ++c) rows << (c ? " " : "") << t(r, c);
  }
  n.append_attribute("rows") = rows.str().c_str();
}

}  // namespace

void writeOcclusionXml(const ortho::NeedleMark& maxillary, const ortho::NeedleMark& mandible,
                       const ortho::OcclusionCorrection& c, const std::string& examCode,
                       const std::filesystem::path& path) {
  pugi::xml_document doc;
  auto root = doc.append_child("occlusion");
  root.append_attribute("exam") = examCode.c_str();
  root.append_attribute("frame") = "maxillary patient frame rotated by R (bed slope removed)";
  root.append_attribute("dist-z-mm") = c.distZ;
  root.append_attribute("bed-slope-deg") = c.slopeDeg;
  root.append_attribute("tilt-x-deg") = c.tiltXDeg;
  root.append_attribute("tilt-y-deg") = c.tiltYDeg;
  appendMark(root, maxillary);
  appendMark(root, mandible);
  appendVec(root, "error-vector-mm", c.errorVector);
  appendTransform(root, "maxillary-transform", c.maxillary);
  appendTransform(root, "mandible-transform", c.mandible);
  std::ostringstream out;
  doc.save(out, "  ");
  batch::writeFileAtomically(path, out.str());
}

}  // namespace divitor::render
