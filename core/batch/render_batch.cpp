#include "core/batch/render_batch.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <fstream>
#include <map>
#include <sstream>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"
#include "core/batch/exam_code.h"
#include "core/batch/strict_xml.h"
#include "core/error/error.h"
#include "core/vocabulary/plain_text.h"
#include "core/vocabulary/uid.h"

namespace divitor::batch {

namespace {

constexpr std::size_t kMaxBatchBytes = 1 << 20;
constexpr int kMaxBatchDepth = 16;
constexpr std::size_t kMaxKeyImages = 64, kMaxCells = 64;

// ---- the semantic rules, shared by the writer and the parser ----

// Where a rule failed: the parser maps it to a node (and line), the writer to a name.
enum class Part { Root, Exam, Series, Preprocessing, Rotation, Segmentation, ReferenceMarks, Mark, KeyImage, Cell, Outputs };
struct Place {
  Part part = Part::Root;
  std::size_t index = 0, sub = 0;
};

class Reporter {
 public:
  virtual ~Reporter() = default;
  [[noreturn]] virtual void fail(Place place, const char* attribute, const std::string& what) const = 0;
};

bool hasSeriesRole(const RenderBatch& b, Arch role) {
  return std::any_of(b.series.begin(), b.series.end(), [&](const BatchSeries& s) { return s.role == role; });
}

// A key image may name a jaw of a series holding both.
bool keyImageRoleOk(const RenderBatch& b, Arch role) { return hasSeriesRole(b, role) || hasSeriesRole(b, Arch::Both); }

bool fdiOk(int fdi, Arch role) {
  const int quadrant = fdi / 10, tooth = fdi % 10;
  if (quadrant < 1 || quadrant > 8 || tooth < 1) return false;
  if (tooth > (quadrant <= 4 ? 8 : 5)) return false;
  const bool upper = quadrant == 1 || quadrant == 2 || quadrant == 5 || quadrant == 6;
  if (role == Arch::Maxillary) return upper;
  if (role == Arch::Mandible) return !upper;
  return true;
}

std::string rangeText(double lo, double hi) {
  std::ostringstream s;
  s << "must be in " << lo << ".." << hi;
  return s.str();
}

void checkRange(const Reporter& r, Place p, const char* attribute, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) r.fail(p, attribute, rangeText(lo, hi));
}

void checkSeries(const RenderBatch& b, const Reporter& r) {
  if (b.series.empty()) r.fail({Part::Root}, nullptr, "no <series>");
  if (b.series.size() > 2) r.fail({Part::Series, 2}, nullptr, "at most two series (maxillary and mandible, or both)");
  for (std::size_t i = 0; i < b.series.size(); ++i) {
    const BatchSeries& s = b.series[i];
    const Place p{Part::Series, i};
    if (!vocabulary::isValidUid(s.seriesUid)) r.fail(p, "series-uid", "not a DICOM UID (digits and dots, at most 64)");
    if (!vocabulary::isValidUid(s.studyUid)) r.fail(p, "study-uid", "not a DICOM UID (digits and dots, at most 64)");
    if (s.directory.empty()) r.fail(p, "directory", "missing");
    if (!vocabulary::isPlainText(s.directory, 4096)) r.fail(p, "directory", "control characters or longer than 4096");
    if (!vocabulary::isPlainText(s.header, 4096)) r.fail(p, "header", "control characters or longer than 4096");
    if (s.instances && (*s.instances < 1 || *s.instances > 100000)) r.fail(p, "instances", "must be in 1..100000");
    for (std::size_t j = 0; j < i; ++j) {
      if (b.series[j].role == s.role) r.fail(p, "role", std::string("two series with role ") + archName(s.role));
      if (b.series[j].seriesUid == s.seriesUid) r.fail(p, "series-uid", "the same series twice");
      if (b.series[j].role == Arch::Both || s.role == Arch::Both)
        r.fail(p, "role", "a series with role both must be the only series");
    }
  }
}

void checkImageSettings(const RenderBatch& b, const Reporter& r) {
  const Preprocessing& pre = b.preprocessing;
  checkRange(r, {Part::Preprocessing}, "brightness", pre.brightness, -2000, 2000);
  if (!(pre.contrast > 0 && pre.contrast <= 10)) r.fail({Part::Preprocessing}, "contrast", "must be in (0, 10]");
  checkRange(r, {Part::Preprocessing}, "smoothing", pre.smoothing, 0, 10);
  checkRange(r, {Part::Rotation}, "x", pre.rotation.x, -360, 360);
  checkRange(r, {Part::Rotation}, "y", pre.rotation.y, -360, 360);
  checkRange(r, {Part::Rotation}, "z", pre.rotation.z, -360, 360);
  if (b.segmentation.thresholdHu)
    checkRange(r, {Part::Segmentation}, "threshold", *b.segmentation.thresholdHu, -1024, 3071);
}

void checkMarks(const RenderBatch& b, const Reporter& r) {
  std::map<Arch, int> perRole;
  for (std::size_t i = 0; i < b.referenceMarks.manual.size(); ++i) {
    const ReferenceMark& m = b.referenceMarks.manual[i];
    const Place p{Part::Mark, i};
    if (!hasSeriesRole(b, m.role)) r.fail(p, "role", std::string("no series with role ") + archName(m.role));
    if (++perRole[m.role] > 2) r.fail(p, "role", std::string("more than two marks for ") + archName(m.role));
    checkRange(r, p, "slice", m.slice, 0, 100000);
    checkRange(r, p, "column", m.column, 0, 100000);
    checkRange(r, p, "row", m.row, 0, 100000);
  }
}

void checkToothGrid(const RenderBatch& b, const Reporter& r) {
  if (b.toothGrid.size() > kMaxKeyImages) r.fail({Part::KeyImage, kMaxKeyImages}, nullptr, "too many key images");
  for (std::size_t k = 0; k < b.toothGrid.size(); ++k) {
    const KeyImage& key = b.toothGrid[k];
    const Place p{Part::KeyImage, k};
    if (!keyImageRoleOk(b, key.role)) r.fail(p, "role", std::string("no series with role ") + archName(key.role));
    checkRange(r, p, "slice", key.slice, 0, 100000);
    if (key.cells.empty()) r.fail(p, nullptr, "no <cell>");
    if (key.cells.size() > kMaxCells) r.fail({Part::Cell, k, kMaxCells}, nullptr, "too many cells");
    for (std::size_t c = 0; c < key.cells.size(); ++c) {
      const ToothCell& cell = key.cells[c];
      const Place pc{Part::Cell, k, c};
      if (!fdiOk(cell.fdi, key.role))
        r.fail(pc, "fdi", std::string("not an FDI tooth number of the ") + archName(key.role) + " jaw");
      for (std::size_t d = 0; d < c; ++d)
        if (key.cells[d].fdi == cell.fdi) r.fail(pc, "fdi", "tooth given twice in one key image");
      checkRange(r, pc, "column", cell.column, 0, 100000);
      checkRange(r, pc, "row", cell.row, 0, 100000);
      if (!(cell.width > 0 && cell.width <= 100000)) r.fail(pc, "width", "must be in (0, 100000]");
      if (!(cell.height > 0 && cell.height <= 100000)) r.fail(pc, "height", "must be in (0, 100000]");
    }
  }
}

void check(const RenderBatch& b, const Reporter& r) {
  if (b.version != kRenderBatchVersion)
    r.fail({Part::Root}, "version",
           "unsupported version " + std::to_string(b.version) + " (this build reads " +
               std::to_string(kRenderBatchVersion) + ")");
  if (!isValidExamCode(b.examCode))
    r.fail({Part::Exam}, "code", "exam code must be 1..64 of A-Z a-z 0-9 . _ - (not starting with . or -)");
  if (!vocabulary::isPlainText(b.clinic, 128)) r.fail({Part::Exam}, "clinic", "control characters or longer than 128");
  checkSeries(b, r);
  checkImageSettings(b, r);
  checkMarks(b, r);
  checkToothGrid(b, r);
  if (b.outputs.empty()) r.fail({Part::Outputs}, nullptr, "no <output>");
  for (std::size_t i = 0; i < b.outputs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (b.outputs[i] == b.outputs[j])
        r.fail({Part::Outputs}, nullptr, std::string("output ") + outputName(b.outputs[i]) + " given twice");
}

// Names for errors in a batch held in memory.
class StructReporter final : public Reporter {
 public:
  explicit StructReporter(std::string where) : where_(std::move(where)) {}
  [[noreturn]] void fail(Place place, const char* attribute, const std::string& what) const override {
    static const char* names[] = {"render-batch",  "exam", "series",   "preprocessing", "rotation", "segmentation",
                                  "reference-marks", "mark", "key-image", "cell",          "outputs"};
    std::string element = names[static_cast<int>(place.part)];
    if (place.part == Part::Series || place.part == Part::Mark || place.part == Part::KeyImage)
      element += "[" + std::to_string(place.index + 1) + "]";
    if (place.part == Part::Cell)
      element = "key-image[" + std::to_string(place.index + 1) + "] cell[" + std::to_string(place.sub + 1) + "]";
    throwBadInput(where_, "<" + element + (attribute ? std::string(" ") + attribute : "") + ">: " + what);
  }

 private:
  std::string where_;
};

// ---- writing ----

std::string numberText(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : "0";
}

void setNumber(pugi::xml_node n, const char* name, double v) { n.append_attribute(name) = numberText(v).c_str(); }
void setText(pugi::xml_node n, const char* name, const std::string& v) { n.append_attribute(name) = v.c_str(); }
void setInt(pugi::xml_node n, const char* name, long long v) { n.append_attribute(name) = std::to_string(v).c_str(); }

std::vector<Output> sortedOutputs(std::vector<Output> outputs) {
  std::sort(outputs.begin(), outputs.end());
  return outputs;
}

// ---- parsing ----

// Maps a rule's place to the element that holds it, for the line number.
class NodeReporter final : public Reporter {
 public:
  explicit NodeReporter(const StrictXml& xml) : xml_(xml) {}
  pugi::xml_node exam, preprocessing, rotation, segmentation, referenceMarks, outputs;
  std::vector<pugi::xml_node> series, marks, keyImages;
  std::vector<std::vector<pugi::xml_node>> cells;

  [[noreturn]] void fail(Place place, const char* attribute, const std::string& what) const override {
    const pugi::xml_node node = nodeFor(place);
    if (attribute) xml_.failAttribute(node, attribute, what);
    xml_.fail(node, what);
  }

 private:
  const StrictXml& xml_;
  static pugi::xml_node at(const std::vector<pugi::xml_node>& v, std::size_t i, pugi::xml_node fallback) {
    return i < v.size() ? v[i] : fallback;
  }
  pugi::xml_node or_(pugi::xml_node n, pugi::xml_node fallback) const { return n ? n : fallback; }
  pugi::xml_node nodeFor(Place p) const {
    const pugi::xml_node root = xml_.root();
    switch (p.part) {
      case Part::Root: return root;
      case Part::Exam: return or_(exam, root);
      case Part::Series: return at(series, p.index, root);
      case Part::Preprocessing: return or_(preprocessing, root);
      case Part::Rotation: return or_(rotation, or_(preprocessing, root));
      case Part::Segmentation: return or_(segmentation, root);
      case Part::ReferenceMarks: return or_(referenceMarks, root);
      case Part::Mark: return at(marks, p.index, or_(referenceMarks, root));
      case Part::KeyImage: return at(keyImages, p.index, root);
      case Part::Cell:
        return p.index < cells.size() ? at(cells[p.index], p.sub, keyImages[p.index]) : root;
      case Part::Outputs: return or_(outputs, root);
    }
    return root;
  }
};

int intAttribute(const StrictXml& x, pugi::xml_node n, const char* name) {
  if (!n.attribute(name)) x.failAttribute(n, name, "missing");
  return static_cast<int>(*x.integer(n, name, INT_MIN, INT_MAX));
}

double numberAttribute(const StrictXml& x, pugi::xml_node n, const char* name) {
  if (!n.attribute(name)) x.failAttribute(n, name, "missing");
  return *x.number(n, name, -1e300, 1e300);
}

double optionalNumber(const StrictXml& x, pugi::xml_node n, const char* name, double fallback) {
  return x.number(n, name, -1e300, 1e300).value_or(fallback);
}

Arch roleAttribute(const StrictXml& x, pugi::xml_node n) {
  const std::string text = x.requiredText(n, "role");
  const auto arch = archFromName(text);
  if (!arch) x.failAttribute(n, "role", "expected maxillary, mandible or both");
  return *arch;
}

void parseSeries(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  for (pugi::xml_node n : x.root().children("series")) {
    x.allowOnly(n, {"role", "series-uid", "study-uid", "directory", "header", "instances"});
    where.series.push_back(n);
    BatchSeries s;
    s.role = roleAttribute(x, n);
    s.seriesUid = x.requiredText(n, "series-uid");
    s.studyUid = x.requiredText(n, "study-uid");
    s.directory = x.requiredText(n, "directory");
    s.header = x.text(n, "header").value_or("");
    if (n.attribute("instances")) s.instances = intAttribute(x, n, "instances");
    b.series.push_back(std::move(s));
  }
}

void parsePreprocessing(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  const pugi::xml_node pre = x.optionalChild(x.root(), "preprocessing");
  if (!pre) return;
  where.preprocessing = pre;
  x.allowOnly(pre, {"brightness", "contrast", "smoothing"}, {"rotation"});
  b.preprocessing.brightness = optionalNumber(x, pre, "brightness", 0);
  b.preprocessing.contrast = optionalNumber(x, pre, "contrast", 1);
  b.preprocessing.smoothing = optionalNumber(x, pre, "smoothing", 0);
  const pugi::xml_node rot = x.optionalChild(pre, "rotation");
  if (!rot) return;
  where.rotation = rot;
  x.allowOnly(rot, {"x", "y", "z"});
  b.preprocessing.rotation = {optionalNumber(x, rot, "x", 0), optionalNumber(x, rot, "y", 0),
                              optionalNumber(x, rot, "z", 0)};
}

void parseSegmentation(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  const pugi::xml_node seg = x.optionalChild(x.root(), "segmentation");
  if (!seg) return;
  where.segmentation = seg;
  x.allowOnly(seg, {"threshold"});
  const auto threshold = x.text(seg, "threshold");
  if (!threshold || *threshold == "auto") return;
  b.segmentation.thresholdHu = *x.number(seg, "threshold", -1e300, 1e300);
}

void parseReferenceMarks(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  const pugi::xml_node marks = x.optionalChild(x.root(), "reference-marks");
  if (!marks) return;
  where.referenceMarks = marks;
  x.allowOnly(marks, {"detect"}, {"mark"});
  const std::string detect = x.text(marks, "detect").value_or("auto");
  if (detect != "auto" && detect != "off") x.failAttribute(marks, "detect", "expected auto or off");
  b.referenceMarks.detect = detect == "auto";
  for (pugi::xml_node n : marks.children("mark")) {
    x.allowOnly(n, {"role", "slice", "column", "row"});
    where.marks.push_back(n);
    b.referenceMarks.manual.push_back(
        {roleAttribute(x, n), intAttribute(x, n, "slice"), numberAttribute(x, n, "column"), numberAttribute(x, n, "row")});
  }
}

void parseToothGrid(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  const pugi::xml_node grid = x.optionalChild(x.root(), "tooth-grid");
  if (!grid) return;
  x.allowOnly(grid, {}, {"key-image"});
  for (pugi::xml_node k : grid.children("key-image")) {
    x.allowOnly(k, {"role", "slice"}, {"cell"});
    where.keyImages.push_back(k);
    where.cells.emplace_back();
    KeyImage key{roleAttribute(x, k), intAttribute(x, k, "slice"), {}};
    for (pugi::xml_node c : k.children("cell")) {
      x.allowOnly(c, {"fdi", "column", "row", "width", "height"});
      where.cells.back().push_back(c);
      key.cells.push_back({intAttribute(x, c, "fdi"), numberAttribute(x, c, "column"), numberAttribute(x, c, "row"),
                           numberAttribute(x, c, "width"), numberAttribute(x, c, "height")});
    }
    b.toothGrid.push_back(std::move(key));
  }
}

void parseOutputs(const StrictXml& x, NodeReporter& where, RenderBatch& b) {
  const pugi::xml_node outputs = x.optionalChild(x.root(), "outputs");
  if (!outputs) return;  // every output
  where.outputs = outputs;
  x.allowOnly(outputs, {}, {"output"});
  b.outputs.clear();
  for (pugi::xml_node n : outputs.children("output")) {
    x.allowOnly(n, {"name"});
    const auto output = outputFromName(x.requiredText(n, "name"));
    if (!output) x.failAttribute(n, "name", "unknown output");
    if (std::find(b.outputs.begin(), b.outputs.end(), *output) != b.outputs.end())
      x.failAttribute(n, "name", "given twice");
    b.outputs.push_back(*output);
  }
  std::sort(b.outputs.begin(), b.outputs.end());
}

// The schema's order (config/render-batch.xsd), so that the XSD and this reader agree.
void checkOrder(const StrictXml& x) {
  static const char* order[] = {"exam", "series", "preprocessing", "segmentation", "reference-marks", "tooth-grid", "outputs"};
  std::size_t rank = 0;
  for (pugi::xml_node n : x.root().children()) {
    if (n.type() != pugi::node_element) continue;
    std::size_t r = 0;
    while (r < std::size(order) && std::string_view(order[r]) != n.name()) ++r;
    if (r < rank)
      x.fail(n, "out of order: the elements go exam, series, preprocessing, segmentation, reference-marks, "
                "tooth-grid, outputs");
    rank = r;
  }
}

}  // namespace

const char* outputName(Output output) {
  switch (output) {
    case Output::ArchStl: return "arch-stl";
    case Output::ArchPly: return "arch-ply";
    case Output::OccludedModel: return "occluded-model";
    case Output::ToothMeshes: return "tooth-meshes";
    case Output::Measurements: return "measurements";
    case Output::Cuts: return "cuts";
    case Output::Snapshots: return "snapshots";
    case Output::Volume: return "volume";
    case Output::Previews: return "previews";
  }
  return "?";
}

std::vector<Output> allOutputs() {
  return {Output::ArchStl,      Output::ArchPly, Output::OccludedModel, Output::ToothMeshes, Output::Measurements,
          Output::Cuts,         Output::Snapshots, Output::Volume,      Output::Previews};
}

std::optional<Output> outputFromName(std::string_view name) {
  for (Output o : allOutputs())
    if (name == outputName(o)) return o;
  return std::nullopt;
}

void validateRenderBatch(const RenderBatch& batch, const std::string& where) { check(batch, StructReporter(where)); }

std::string renderBatchToXml(const RenderBatch& b) {
  validateRenderBatch(b, "render batch " + b.examCode);
  pugi::xml_document doc;
  pugi::xml_node root = doc.append_child("render-batch");
  setInt(root, "version", b.version);
  pugi::xml_node exam = root.append_child("exam");
  setText(exam, "code", b.examCode);
  if (!b.clinic.empty()) setText(exam, "clinic", b.clinic);
  for (const BatchSeries& s : b.series) {
    pugi::xml_node n = root.append_child("series");
    setText(n, "role", archName(s.role));
    setText(n, "series-uid", s.seriesUid);
    setText(n, "study-uid", s.studyUid);
    setText(n, "directory", s.directory);
    if (!s.header.empty()) setText(n, "header", s.header);
    if (s.instances) setInt(n, "instances", *s.instances);
  }
  pugi::xml_node pre = root.append_child("preprocessing");
  setNumber(pre, "brightness", b.preprocessing.brightness);
  setNumber(pre, "contrast", b.preprocessing.contrast);
  setNumber(pre, "smoothing", b.preprocessing.smoothing);
  pugi::xml_node rot = pre.append_child("rotation");
  setNumber(rot, "x", b.preprocessing.rotation.x);
  setNumber(rot, "y", b.preprocessing.rotation.y);
  setNumber(rot, "z", b.preprocessing.rotation.z);
  pugi::xml_node seg = root.append_child("segmentation");
  if (b.segmentation.thresholdHu)
    setNumber(seg, "threshold", *b.segmentation.thresholdHu);
  else
    setText(seg, "threshold", "auto");
  pugi::xml_node marks = root.append_child("reference-marks");
  setText(marks, "detect", b.referenceMarks.detect ? "auto" : "off");
  for (const ReferenceMark& m : b.referenceMarks.manual) {
    pugi::xml_node n = marks.append_child("mark");
    setText(n, "role", archName(m.role));
    setInt(n, "slice", m.slice);
    setNumber(n, "column", m.column);
    setNumber(n, "row", m.row);
  }
  if (!b.toothGrid.empty()) {
    pugi::xml_node grid = root.append_child("tooth-grid");
    for (const KeyImage& key : b.toothGrid) {
      pugi::xml_node k = grid.append_child("key-image");
      setText(k, "role", archName(key.role));
      setInt(k, "slice", key.slice);
      for (const ToothCell& cell : key.cells) {
        pugi::xml_node c = k.append_child("cell");
        setInt(c, "fdi", cell.fdi);
        setNumber(c, "column", cell.column);
        setNumber(c, "row", cell.row);
        setNumber(c, "width", cell.width);
        setNumber(c, "height", cell.height);
      }
    }
  }
  pugi::xml_node outputs = root.append_child("outputs");
  for (Output o : sortedOutputs(b.outputs)) setText(outputs.append_child("output"), "name", outputName(o));
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

void writeRenderBatchFile(const RenderBatch& batch, const std::filesystem::path& path) {
  writeFileAtomically(path, renderBatchToXml(batch));
}

RenderBatch parseRenderBatch(std::string_view xml, const std::string& where) {
  const StrictXml x(xml, where, "render-batch", {kMaxBatchBytes, kMaxBatchDepth});
  const pugi::xml_node root = x.root();
  NodeReporter reporter(x);
  RenderBatch b;
  // The version first: a newer file may have elements this build does not know.
  if (!root.attribute("version")) x.failAttribute(root, "version", "missing");
  b.version = static_cast<int>(*x.integer(root, "version", 0, INT_MAX));
  if (b.version != kRenderBatchVersion) check(b, reporter);
  x.allowOnly(root, {"version"},
              {"exam", "series", "preprocessing", "segmentation", "reference-marks", "tooth-grid", "outputs"});
  checkOrder(x);
  reporter.exam = x.optionalChild(root, "exam");
  if (!reporter.exam) x.fail(root, "missing <exam>");
  x.allowOnly(reporter.exam, {"code", "clinic"});
  b.examCode = x.requiredText(reporter.exam, "code");
  b.clinic = x.text(reporter.exam, "clinic").value_or("");
  parseSeries(x, reporter, b);
  parsePreprocessing(x, reporter, b);
  parseSegmentation(x, reporter, b);
  parseReferenceMarks(x, reporter, b);
  parseToothGrid(x, reporter, b);
  parseOutputs(x, reporter, b);
  check(b, reporter);
  return b;
}

RenderBatch readRenderBatchFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwIo(path.string(), "cannot open");
  // Read one byte past the limit so that an oversized file is refused without reading it all.
  std::string bytes(kMaxBatchBytes + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throwIo(path.string(), "read failed");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return parseRenderBatch(bytes, path.string());
}

}  // namespace divitor::batch
