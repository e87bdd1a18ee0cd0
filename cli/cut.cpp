// divitor cut MODEL -o OUT (--midsagittal | --axis x|y|z --at MM [--keep above|below] |
// --plane PX,PY,PZ,NX,NY,NZ) [--open] [--sections OUT.csv] [--snapshot OUT.png]: a virtual
// cut of a model, capped or open, with the section polylines where the plane meets it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/error/error.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/plane_cut.h"
#include "core/mesh/snapshot.h"
#include "core/mesh/validation.h"
#include "core/ortho/section_contacts.h"
#include "core/render/model_views.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor cut MODEL -o OUT [plane] [--open] [--sections OUT.csv] [--snapshot OUT.png]\n"
    "\n"
    "Clips a model (.stl, .ply, .obj) by a plane and writes the kept part (by extension),\n"
    "capped unless --open; prints each section polyline (length, closed, points).\n"
    "The plane, one of:\n"
    "  --midsagittal                  x = centre of the model's extent, the patient's left half kept\n"
    "  --axis x|y|z --at MM           the plane axis = MM; keeps the side above MM\n"
    "    [--keep above|below]           (or below)\n"
    "  --plane PX,PY,PZ,NX,NY,NZ      a point and a normal pointing to the side cut away\n"
    "Outputs:\n"
    "  -o, --out OUT                  the kept part (.stl binary, .ply, .obj)\n"
    "  --sections OUT.csv             the section polylines: section,closed,point,x,y,z (mm)\n"
    "  --snapshot OUT.png             the cut face seen from the side cut away\n"
    "  --label TEXT                   the snapshot's label (default: the model's file name)\n"
    "Contacts (on two arches in occlusion, e.g. from divitor occlude):\n"
    "  --against OTHER                the opposing arch in the same frame: prints where MODEL's and\n"
    "                                 OTHER's sections come within the tolerance, and their closest approach\n"
    "  --contact-tolerance MM         default 0.3\n";

std::vector<double> parseNumbers(const std::string& text, const std::string& option) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(v))
      throwUsage("option --" + option + ": '" + part + "' is not a number");
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

Plane planeFromArgs(const Args& args, const Mesh& mesh) {
  const int given = (args.has("midsagittal") ? 1 : 0) + (args.value("axis") ? 1 : 0) + (args.value("plane") ? 1 : 0);
  if (given != 1) throwUsage("cut: give exactly one of --midsagittal, --axis/--at, --plane\n" + std::string(kUsage));
  if (args.has("midsagittal")) return render::midSagittalPlane(mesh);
  if (const auto text = args.value("plane")) {
    const auto v = parseNumbers(*text, "plane");
    if (v.size() != 6) throwUsage("option --plane: expected six numbers PX,PY,PZ,NX,NY,NZ, got " + std::to_string(v.size()));
    const Vec3 n{v[3], v[4], v[5]};
    if (norm(n) < 1e-12) throwUsage("option --plane: the normal is zero");
    return Plane{{v[0], v[1], v[2]}, n};
  }
  const std::string axis = args.value("axis").value_or("");
  if (axis != "x" && axis != "y" && axis != "z") throwUsage("option --axis: expected x, y or z, got '" + axis + "'");
  if (!args.value("at")) throwUsage("option --axis needs --at MM");
  const double at = parseNumbers(args.value("at").value_or(""), "at").at(0);
  const std::string keep = args.value("keep").value_or("above");
  if (keep != "above" && keep != "below") throwUsage("option --keep: expected above or below, got '" + keep + "'");
  const double sign = keep == "above" ? -1 : 1;  // the normal points to the side cut away
  Vec3 point{}, normal{};
  const int a = axis[0] - 'x';
  (a == 0 ? point.x : a == 1 ? point.y : point.z) = at;
  (a == 0 ? normal.x : a == 1 ? normal.y : normal.z) = sign;
  return Plane{point, normal};
}

void writeSectionsCsv(const PlaneCut& cut, const std::string& path) {
  std::ofstream out(path);
  if (!out) throwIo(path, "cannot create the sections file");
  out << "section,closed,point,x_mm,y_mm,z_mm\n";
  out.precision(9);
  for (size_t s = 0; s < cut.sections.size(); ++s)
    for (size_t i = 0; i < cut.sections[s].points.size(); ++i) {
      const Vec3 p = cut.sections[s].points[i];
      out << s << ',' << (cut.sections[s].closed ? "yes" : "no") << ',' << i << ',' << p.x << ',' << p.y << ',' << p.z << '\n';
    }
  out.flush();
  if (!out) throwIo(path, "write failed");
}

int runCut(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "axis", "at", "keep", "plane", "sections", "snapshot", "label", "against", "contact-tolerance"},
                  {"help", "midsagittal", "open"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage("cut: expected one MODEL file\n" + std::string(kUsage));
  const std::string model = args.positionals()[0];
  const std::string outPath = args.required("out");
  const Mesh mesh = readMeshFile(model);
  if (mesh.triangles.empty()) throwBadInput(model, "the model has no triangles");
  const Plane plane = planeFromArgs(args, mesh);
  const bool cap = !args.has("open");
  if (cap && !validateMesh(mesh).closed())
    throwBadInput(model, "the model is not a closed surface, so its cut cannot be capped (use --open)");
  const PlaneCut cut = cutByPlane(mesh, plane, cap);
  if (cut.kept.triangles.empty()) throwBadInput(model, "the plane leaves nothing of the model on the kept side");
  writeMeshFile(cut.kept, outPath);

  std::printf("plane: point (%.3f, %.3f, %.3f) mm, normal (%.4f, %.4f, %.4f)\n", plane.point.x, plane.point.y,
              plane.point.z, plane.normal.x, plane.normal.y, plane.normal.z);
  std::printf("kept: %zu triangles (%zu in the cap), %s\n", cut.kept.triangles.size(), cut.capTriangles,
              cap ? "capped" : "open");
  std::printf("sections: %zu\n", cut.sections.size());
  for (size_t s = 0; s < cut.sections.size(); ++s)
    std::printf("  section %zu: %s, %zu points, length %.3f mm\n", s, cut.sections[s].closed ? "closed" : "open",
                cut.sections[s].points.size(), cut.sections[s].length);
  std::printf("wrote: %s\n", outPath.c_str());
  if (const auto other = args.value("against")) {
    const double tolerance = args.number("contact-tolerance", 0.3);
    if (!(tolerance >= 0)) throwUsage("option --contact-tolerance must be >= 0");
    const Mesh opposing = readMeshFile(*other);
    const auto c = ortho::findSectionContacts(cut.sections, cutByPlane(opposing, plane, false).sections, tolerance);
    std::printf("contacts with %s (within %.3f mm): %zu\n", other->c_str(), tolerance, c.contacts.size());
    for (const auto& x : c.contacts)
      std::printf("  contact: %.3f mm apart over %.3f mm, at (%.3f, %.3f, %.3f) / (%.3f, %.3f, %.3f)\n", x.distance,
                  x.length, x.maxillaryPoint.x, x.maxillaryPoint.y, x.maxillaryPoint.z, x.mandiblePoint.x,
                  x.mandiblePoint.y, x.mandiblePoint.z);
    if (std::isfinite(c.closest.distance))
      std::printf("closest approach: %.3f mm, at (%.3f, %.3f, %.3f) / (%.3f, %.3f, %.3f)\n", c.closest.distance,
                  c.closest.maxillaryPoint.x, c.closest.maxillaryPoint.y, c.closest.maxillaryPoint.z,
                  c.closest.mandiblePoint.x, c.closest.mandiblePoint.y, c.closest.mandiblePoint.z);
    else
      std::printf("closest approach: none (%s has no section in this plane)\n", other->c_str());
  }
  if (const auto csv = args.value("sections")) {
    writeSectionsCsv(cut, *csv);
    std::printf("wrote: %s\n", csv->c_str());
  }
  if (const auto png = args.value("snapshot")) {
    SnapshotOptions so;
    so.label = args.value("label").value_or(std::filesystem::path(model).filename().string() + " cut");
    writePng(renderSnapshot(cut.kept, render::viewOfCut(plane), so).image, *png);
    std::printf("wrote: %s\n", png->c_str());
  }
  return 0;
}

}  // namespace

const Registration reg{"cut", "virtual cut of a model by a plane, capped or open, with its sections", runCut};

}  // namespace divitor::cli
