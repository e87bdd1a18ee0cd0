#include "core/render/model_views.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error/error.h"
#include "core/mesh/stl.h"

namespace divitor::render {

namespace fs = std::filesystem;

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
  for (const auto& [attr, v] : {std::pair{"point", plane.point}, std::pair{"normal", plane.normal}}) {
    const std::string text = std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z);
    node.append_attribute(attr) = text.c_str();
  }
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
