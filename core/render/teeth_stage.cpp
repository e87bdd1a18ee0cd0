#include "core/render/teeth_stage.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "core/ortho/tooth_grid.h"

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

namespace {

// The stage's settings for the arch's grid `grid` (empty: the proposal).
std::string teethSettings(const std::vector<batch::KeyImage>& grid, batch::Arch arch, const batch::RenderBatch& b) {
  std::ostringstream out;
  char number[64];
  auto put = [&](double v) {
    std::snprintf(number, sizeof number, " %.17g", v);
    out << number;
  };
  out << "arch " << batch::archName(arch) << "\nthreshold";
  if (b.segmentation.thresholdHu) put(*b.segmentation.thresholdHu);
  else out << " auto";
  out << "\ngrid " << (grid.empty() ? "proposed" : "given");
  for (const batch::KeyImage& k : grid) {
    out << "\nkey " << k.slice;
    for (const batch::ToothCell& c : k.cells) {
      out << "\ncell " << c.fdi;
      for (const double v : {c.column, c.row, c.width, c.height}) put(v);
    }
  }
  out << "\n";
  return out.str();
}

std::string teethEntry(batch::Arch arch) { return std::string(batch::archName(arch)) + "-teeth"; }

// ArchTeeth but its meshes, as lines of the stage cache's record; the meshes are the
// labelled model, cut back into teeth by the vertex and triangle counts of each.
std::string teethRecord(const ArchTeeth& t) {
  const ortho::TeethResult& r = t.result;
  std::ostringstream out;
  char number[64];
  std::snprintf(number, sizeof number, "%.17g", r.plasterHu);
  out << "failure-bytes " << t.failure.size() << "\n" << t.failure << "\n";
  out << "proposed " << r.proposed << "\nplaster-hu " << number << "\n";
  out << "levels " << r.levels.crownStep << ' ' << r.levels.baseEdge << ' ' << r.levels.baseBack << ' '
      << r.levels.crownEnd << ' ' << r.levels.plasterPixels.size();
  for (const size_t p : r.levels.plasterPixels) out << ' ' << p;
  out << "\nmissing " << r.missing.size();
  for (const int fdi : r.missing) out << ' ' << fdi;
  out << "\nteeth " << r.teeth.size() << "\n";
  for (size_t i = 0; i < r.teeth.size(); ++i) {
    const ortho::ToothSummary& s = r.summary[i];
    out << "tooth " << s.fdi << ' ' << r.teeth[i].mesh.vertices.size() << ' ' << r.teeth[i].mesh.triangles.size() << ' '
        << s.voxels << ' ' << s.triangles << ' ' << s.closed << ' ' << s.firstSlice << ' ' << s.lastSlice << ' '
        << s.faceSlice << ' ' << s.reanchored << "\n";
  }
  out << "grid " << r.grid.size() << "\n";
  for (const batch::KeyImage& k : r.grid) {
    out << "key " << batch::archName(k.role) << ' ' << k.slice << ' ' << k.cells.size() << "\n";
    for (const batch::ToothCell& c : k.cells) {
      out << "cell " << c.fdi;
      for (const double v : {c.column, c.row, c.width, c.height}) {
        std::snprintf(number, sizeof number, " %.17g", v);
        out << number;
      }
      out << "\n";
    }
  }
  return out.str();
}

bool expect(std::istream& in, const char* name) {
  std::string word;
  return static_cast<bool>(in >> word) && word == name;
}

std::optional<ArchTeeth> teethFromRecord(const std::string& record, Mesh model, batch::Arch arch) {
  std::istringstream in(record);
  ArchTeeth t;
  t.arch = arch;
  t.attempted = true;
  ortho::TeethResult& r = t.result;
  size_t n = 0;
  if (!expect(in, "failure-bytes") || !(in >> n) || in.get() != '\n') return std::nullopt;
  t.failure.resize(n);
  if (!in.read(t.failure.data(), static_cast<std::streamsize>(n)) || in.get() != '\n') return std::nullopt;
  if (!expect(in, "proposed") || !(in >> r.proposed) || !expect(in, "plaster-hu") || !(in >> r.plasterHu)) return std::nullopt;
  if (!expect(in, "levels") || !(in >> r.levels.crownStep >> r.levels.baseEdge >> r.levels.baseBack >> r.levels.crownEnd >> n))
    return std::nullopt;
  r.levels.plasterPixels.resize(n);
  for (size_t& p : r.levels.plasterPixels)
    if (!(in >> p)) return std::nullopt;
  if (!expect(in, "missing") || !(in >> n)) return std::nullopt;
  r.missing.resize(n);
  for (int& fdi : r.missing)
    if (!(in >> fdi)) return std::nullopt;
  if (!expect(in, "teeth") || !(in >> n)) return std::nullopt;
  size_t vertexBase = 0, triangleBase = 0;
  for (size_t i = 0; i < n; ++i) {
    ortho::ToothSummary s;
    size_t vertices = 0, triangles = 0;
    if (!expect(in, "tooth") || !(in >> s.fdi >> vertices >> triangles >> s.voxels >> s.triangles >> s.closed >>
                                  s.firstSlice >> s.lastSlice >> s.faceSlice >> s.reanchored))
      return std::nullopt;
    if (vertexBase + vertices > model.vertices.size() || triangleBase + triangles > model.triangles.size()) return std::nullopt;
    ortho::ToothMesh tooth;
    tooth.fdi = s.fdi;
    for (size_t v = vertexBase; v < vertexBase + vertices; ++v) {
      if (model.labels.size() != model.vertices.size() || model.labels[v] != s.fdi) return std::nullopt;
      tooth.mesh.vertices.push_back(model.vertices[v]);
    }
    for (size_t f = triangleBase; f < triangleBase + triangles; ++f) {
      Triangle tri = model.triangles[f];
      for (auto& corner : tri) {
        if (corner < vertexBase || corner >= vertexBase + vertices) return std::nullopt;
        corner -= static_cast<uint32_t>(vertexBase);
      }
      tooth.mesh.triangles.push_back(tri);
    }
    vertexBase += vertices;
    triangleBase += triangles;
    r.teeth.push_back(std::move(tooth));
    r.summary.push_back(s);
  }
  if (vertexBase != model.vertices.size() || triangleBase != model.triangles.size()) return std::nullopt;
  if (!expect(in, "grid") || !(in >> n)) return std::nullopt;
  for (size_t i = 0; i < n; ++i) {
    batch::KeyImage k;
    std::string role;
    size_t cells = 0;
    if (!expect(in, "key") || !(in >> role >> k.slice >> cells)) return std::nullopt;
    const auto parsed = batch::archFromName(role);
    if (!parsed) return std::nullopt;
    k.role = *parsed;
    k.cells.resize(cells);
    for (batch::ToothCell& c : k.cells)
      if (!expect(in, "cell") || !(in >> c.fdi >> c.column >> c.row >> c.width >> c.height)) return std::nullopt;
    r.grid.push_back(std::move(k));
  }
  r.model = std::move(model);  // every vertex belongs to a tooth (checked above)
  return t;
}

}  // namespace

std::optional<ArchTeeth> findArchTeeth(const StageCache& cache, const std::string& exam, const ArchVolume& arch,
                                       const batch::RenderBatch& b, const TeethKey& keyOf) {
  if (!cache.enabled()) return std::nullopt;
  const auto grid = shifted(b.toothGrid, arch.arch, -arch.firstSlice);
  auto find = [&](const std::vector<batch::KeyImage>& g) -> std::optional<ArchTeeth> {
    auto e = cache.find(exam, teethEntry(arch.arch), keyOf(teethSettings(g, arch.arch, b)));
    if (!e) return std::nullopt;
    return teethFromRecord(e->record, std::move(e->mesh), arch.arch);
  };
  if (auto hit = find(grid)) return hit;
  if (grid.empty()) return std::nullopt;
  auto proposed = find({});
  if (!proposed || !proposed->failure.empty() || proposed->result.grid != grid) return std::nullopt;
  ortho::validateToothGrid(grid, arch.volume, arch.arch);  // what segmentTeeth checks of a given grid
  proposed->result.proposed = false;
  return proposed;
}

void storeArchTeeth(const StageCache& cache, const std::string& exam, const ArchVolume& arch,
                    const batch::RenderBatch& b, const TeethKey& keyOf, const ArchTeeth& teeth) {
  if (!cache.enabled()) return;
  const auto grid = shifted(b.toothGrid, arch.arch, -arch.firstSlice);
  cache.store(exam, teethEntry(teeth.arch), keyOf(teethSettings(grid, arch.arch, b)), teeth.result.model,
              teethRecord(teeth));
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
