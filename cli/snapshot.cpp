// divitor snapshot MODEL -o OUT.png [--view occlusal|frontal|left|right|all] [options]:
// a shaded picture of a model by the software rasteriser, with a scale bar and a label.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/error/error.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/snapshot.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor snapshot MODEL -o OUT.png [options]\n"
    "\n"
    "Renders a model (.stl, .ply, .obj) in a standard view to PNG (orthographic, z-buffer,\n"
    "shaded; a scale bar in mm at the bottom left and a label at the top left). Views in\n"
    "the model's frame (DICOM LPS): occlusal (from +z, anterior up), frontal (from anterior),\n"
    "left (from the patient's left), right. With --view all, OUT-<view>.png for each.\n"
    "\n"
    "  -o, --out OUT.png      the picture\n"
    "  --view V               occlusal (default), frontal, left, right or all\n"
    "  --width N, --height N  pixels (default 1024 x 768)\n"
    "  --mm-per-pixel X       scale (default: fit the model)\n"
    "  --label TEXT           top-left text, e.g. the exam code (default: the file name)\n"
    "  --flat                 flat shading (default smooth)\n";

StandardView viewFromName(const std::string& name) {
  for (auto v : {StandardView::Occlusal, StandardView::Frontal, StandardView::Left, StandardView::Right})
    if (name == standardViewName(v)) return v;
  throwUsage("option --view: expected occlusal, frontal, left, right or all, got '" + name + "'");
}

int runSnapshot(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "view", "width", "height", "mm-per-pixel", "label"}, {"help", "flat"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage("snapshot: expected one MODEL file\n" + std::string(kUsage));
  const std::string model = args.positionals()[0];
  const std::filesystem::path out = args.required("out");
  SnapshotOptions o;
  o.width = args.integer("width", o.width);
  o.height = args.integer("height", o.height);
  o.mmPerPixel = args.number("mm-per-pixel", 0);
  if (o.mmPerPixel < 0) throwUsage("option --mm-per-pixel must be positive");
  o.smooth = !args.has("flat");
  o.label = args.value("label").value_or(std::filesystem::path(model).filename().string());
  const std::string viewName = args.value("view").value_or("occlusal");
  std::vector<StandardView> views;
  if (viewName == "all")
    views = {StandardView::Occlusal, StandardView::Frontal, StandardView::Left, StandardView::Right};
  else
    views = {viewFromName(viewName)};
  const Mesh mesh = readMeshFile(model);
  if (mesh.triangles.empty()) throwBadInput(model, "the model has no triangles");
  for (const auto v : views) {
    const Snapshot s = renderSnapshot(mesh, standardView(v), o);
    std::filesystem::path path = out;
    if (views.size() > 1) path = out.parent_path() / (out.stem().string() + "-" + standardViewName(v) + out.extension().string());
    writePng(s.image, path);
    std::printf("%s: %dx%d, %.4f mm/pixel, scale bar %.0f mm, wrote %s\n", standardViewName(v), s.image.width,
                s.image.height, s.projection.mmPerPixel, s.scaleBarMm, path.c_str());
  }
  return 0;
}

}  // namespace

const Registration reg{"snapshot", "shaded PNG picture of a model in a standard view", runSnapshot};

}  // namespace divitor::cli
