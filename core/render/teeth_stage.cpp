#include "core/render/teeth_stage.h"

#include <algorithm>
#include <sstream>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

// Key images count slices of their series; an arch split out of a both-jaws series starts
// at firstSlice of it.
std::vector<batch::KeyImage> shifted(const std::vector<batch::KeyImage>& grid, batch::Arch arch, int by) {
  std::vector<batch::KeyImage> out;
  for (batch::KeyImage k : grid)
    if (k.role == arch) {
      k.slice += by;
      out.push_back(std::move(k));
    }
  return out;
}

}  // namespace

ArchTeeth segmentArchTeeth(const ArchVolume& arch, const batch::RenderBatch& b, int threads) {
  ArchTeeth out;
  out.arch = arch.arch;
  out.attempted = true;
  ortho::TeethOptions options;
  options.thresholdHu = b.segmentation.thresholdHu;
  options.threads = std::max(1, threads);
  const auto grid = shifted(b.toothGrid, arch.arch, -arch.firstSlice);
  if (!grid.empty()) {
    out.result = ortho::segmentTeeth(arch.volume, arch.arch, grid, options);
    return out;
  }
  try {
    out.result = ortho::segmentTeeth(arch.volume, arch.arch, {}, options);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadInput) throw;
    out.failure = e.what();
    out.result = ortho::TeethResult{};
  }
  return out;
}

void writeArchTeeth(const ArchTeeth& teeth, const fs::path& outDir, std::vector<std::string>& files) {
  if (teeth.result.teeth.empty()) return;
  const std::string role = batch::archName(teeth.arch);
  fs::create_directories(outDir / "teeth" / role);
  for (const auto& t : teeth.result.teeth) {
    const std::string name = "teeth/" + role + "/tooth-" + std::to_string(t.fdi) + ".stl";
    writeStl(t.mesh, outDir / name);
    files.push_back(name);
  }
  const std::string model = "teeth/" + role + "-teeth.ply";
  writePly(teeth.result.model, outDir / model);
  files.push_back(model);
}

void writeTeethRecords(const std::vector<ArchTeeth>& arches, const std::vector<ArchVolume>& volumes,
                       const batch::RenderBatch& b, const fs::path& outDir, std::vector<std::string>& files) {
  fs::create_directories(outDir / "teeth");
  pugi::xml_document doc;
  auto root = doc.append_child("teeth");
  root.append_attribute("exam") = b.examCode.c_str();
  batch::RenderBatch withGrid = b;
  withGrid.toothGrid.clear();
  for (const auto& a : arches) {
    if (!a.attempted) continue;
    auto node = root.append_child("arch");
    node.append_attribute("role") = batch::archName(a.arch);
    if (!a.failure.empty()) {
      node.append_attribute("status") = "failed";
      node.append_attribute("reason") = a.failure.c_str();
      continue;
    }
    node.append_attribute("status") = "segmented";
    node.append_attribute("grid") = a.result.proposed ? "proposed" : "given";
    node.append_attribute("plaster-hu") = a.result.plasterHu;
    for (size_t i = 0; i < a.result.summary.size(); ++i) {
      const auto& s = a.result.summary[i];
      auto t = node.append_child("tooth");
      t.append_attribute("fdi") = s.fdi;
      t.append_attribute("file") = ("teeth/" + std::string(batch::archName(a.arch)) + "/tooth-" + std::to_string(s.fdi) + ".stl").c_str();
      t.append_attribute("triangles") = static_cast<unsigned long long>(s.triangles);
      t.append_attribute("closed") = s.closed;
      t.append_attribute("first-slice") = s.firstSlice;
      t.append_attribute("last-slice") = s.lastSlice;
      t.append_attribute("reanchored") = s.reanchored;
    }
    for (const int fdi : a.result.missing) node.append_child("missing").append_attribute("fdi") = fdi;
    int firstSlice = 0;
    for (const auto& v : volumes)
      if (v.arch == a.arch) firstSlice = v.firstSlice;
    const auto grid = shifted(a.result.grid, a.arch, firstSlice);
    withGrid.toothGrid.insert(withGrid.toothGrid.end(), grid.begin(), grid.end());
  }
  std::ostringstream xml;
  doc.save(xml, "  ");
  batch::writeFileAtomically(outDir / "teeth/teeth.xml", xml.str());
  files.push_back("teeth/teeth.xml");
  if (!withGrid.toothGrid.empty()) {
    batch::writeRenderBatchFile(withGrid, outDir / "teeth/tooth-grid.render.xml");
    files.push_back("teeth/tooth-grid.render.xml");
  }
}

}  // namespace divitor::render
