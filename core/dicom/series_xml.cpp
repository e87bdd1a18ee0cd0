#include "core/dicom/series_xml.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include <pugixml.hpp>

#include "core/error/error.h"

namespace divitor::dicom {

namespace fs = std::filesystem;

namespace {

// ---- writing ----

std::string formatDouble(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round-trip form
  return std::string(buffer, result.ptr);
}

template <size_t N>
std::string formatDoubles(const std::array<double, N>& values) {
  std::string out;
  for (size_t i = 0; i < N; ++i) out += (i ? " " : "") + formatDouble(values[i]);
  return out;
}
std::string formatVec(const Vec3& v) { return formatDoubles(std::array<double, 3>{v.x, v.y, v.z}); }

void set(pugi::xml_node node, const char* name, const std::string& value) { node.append_attribute(name) = value.c_str(); }
void setOptional(pugi::xml_node node, const char* name, const std::optional<double>& value) {
  if (value) set(node, name, formatDouble(*value));
}
void setOptional(pugi::xml_node node, const char* name, const std::optional<int>& value) {
  if (value) set(node, name, std::to_string(*value));
}
void setBool(pugi::xml_node node, const char* name, bool value) { set(node, name, value ? "true" : "false"); }

template <typename T>
void writeGeometryValue(pugi::xml_node parent, const char* name, const std::optional<T>& value, GeometrySource source,
                        std::string (*format)(const T&)) {
  pugi::xml_node node = parent.append_child(name);
  set(node, "source", geometrySourceName(source));
  if (value) set(node, "value", format(*value));
}

std::string formatPosition(const Vec3& v) { return formatVec(v); }
std::string formatOrientation(const std::array<double, 6>& v) { return formatDoubles(v); }
std::string formatSpacing(const std::array<double, 2>& v) { return formatDoubles(v); }

void writeInstance(pugi::xml_node parent, const InstanceHeader& in) {
  pugi::xml_node node = parent.append_child("instance");
  set(node, "sop-instance-uid", in.sopInstanceUid);
  set(node, "sop-class-uid", in.sopClassUid);
  set(node, "transfer-syntax-uid", in.transferSyntaxUid);
  set(node, "file", in.fileName);
  set(node, "frame", std::to_string(in.frame));
  setOptional(node, "instance-number", in.instanceNumber);
  set(node, "acquisition-date", in.acquisitionDate);
  set(node, "acquisition-time", in.acquisitionTime);
  set(node, "content-date", in.contentDate);
  set(node, "content-time", in.contentTime);
  writeGeometryValue<Vec3>(node, "position", in.position, in.positionSource, formatPosition);
  writeGeometryValue<std::array<double, 6>>(node, "orientation", in.orientation, in.orientationSource, formatOrientation);
  writeGeometryValue<std::array<double, 2>>(node, "pixel-spacing", in.pixelSpacing, in.pixelSpacingSource, formatSpacing);
  pugi::xml_node slice = node.append_child("slice");
  setOptional(slice, "location", in.sliceLocation);
  setOptional(slice, "thickness", in.sliceThickness);
  setOptional(slice, "gantry-tilt", in.gantryTilt);
  pugi::xml_node pixel = node.append_child("pixel");
  set(pixel, "rows", std::to_string(in.pixel.rows));
  set(pixel, "columns", std::to_string(in.pixel.columns));
  set(pixel, "bits-allocated", std::to_string(in.pixel.bitsAllocated));
  set(pixel, "bits-stored", std::to_string(in.pixel.bitsStored));
  set(pixel, "high-bit", std::to_string(in.pixel.highBit));
  setBool(pixel, "signed", in.pixel.isSigned);
  set(pixel, "samples-per-pixel", std::to_string(in.pixel.samplesPerPixel));
  set(pixel, "photometric", in.pixel.photometric);
  pugi::xml_node rescale = node.append_child("rescale");
  setBool(rescale, "present", in.rescale.present);
  set(rescale, "slope", formatDouble(in.rescale.slope));
  set(rescale, "intercept", formatDouble(in.rescale.intercept));
  set(rescale, "type", in.rescale.type);
  pugi::xml_node window = node.append_child("window");
  setOptional(window, "center", in.window.center);
  setOptional(window, "width", in.window.width);
}

void writeGeometry(pugi::xml_node root, const SeriesGeometry& g) {
  pugi::xml_node node = root.append_child("geometry");
  setBool(node, "valid", g.valid);
  set(node, "size", std::to_string(g.size[0]) + " " + std::to_string(g.size[1]) + " " + std::to_string(g.size[2]));
  set(node, "spacing", formatVec(g.spacing));
  set(node, "origin", formatVec(g.origin));
  set(node, "row-axis", formatVec(g.axes[0]));
  set(node, "column-axis", formatVec(g.axes[1]));
  set(node, "slice-axis", formatVec(g.axes[2]));
  setOptional(node, "gantry-tilt", g.gantryTilt);
}

pugi::xml_document toDocument(const GenericHeader& h) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("series-header");
  set(root, "version", kSeriesXmlVersion);
  set(root, "specific-character-set", h.specificCharacterSet);

  pugi::xml_node patient = root.append_child("patient");
  set(patient, "id", h.patient.id);
  set(patient, "name", h.patient.name);
  set(patient, "birth-date", h.patient.birthDate);
  set(patient, "sex", h.patient.sex);
  pugi::xml_node study = root.append_child("study");
  set(study, "instance-uid", h.study.instanceUid);
  set(study, "id", h.study.id);
  set(study, "date", h.study.date);
  set(study, "time", h.study.time);
  set(study, "description", h.study.description);
  set(study, "accession-number", h.study.accessionNumber);
  set(study, "referring-physician", h.study.referringPhysician);
  pugi::xml_node series = root.append_child("series");
  set(series, "instance-uid", h.series.instanceUid);
  set(series, "modality", h.series.modality);
  set(series, "description", h.series.description);
  set(series, "protocol-name", h.series.protocolName);
  set(series, "body-part-examined", h.series.bodyPartExamined);
  set(series, "date", h.series.date);
  set(series, "time", h.series.time);
  setOptional(series, "number", h.series.number);
  pugi::xml_node equipment = root.append_child("equipment");
  set(equipment, "manufacturer", h.equipment.manufacturer);
  set(equipment, "model", h.equipment.model);
  set(equipment, "station-name", h.equipment.stationName);
  set(equipment, "software-versions", h.equipment.softwareVersions);
  set(equipment, "institution-name", h.equipment.institutionName);
  pugi::xml_node management = root.append_child("management");
  set(management, "exam-code", h.management.examCode);
  set(management, "clinic", h.management.clinic);
  set(management, "received-time", h.management.receivedTime);
  set(management, "calling-ae", h.management.callingAe);
  set(management, "arch", h.management.arch);

  writeGeometry(root, h.geometry);
  pugi::xml_node instances = root.append_child("instances");
  for (const auto& in : h.instances) writeInstance(instances, in);
  pugi::xml_node privateElements = root.append_child("private-elements");
  for (const auto& [tag, value] : h.privateElements) {
    pugi::xml_node element = privateElements.append_child("element");
    set(element, "tag", tag);
    set(element, "value", value);
  }
  pugi::xml_node warnings = root.append_child("warnings");
  for (const auto& w : h.warnings) warnings.append_child("warning").text() = w.c_str();
  return doc;
}

// ---- reading ----

class XmlReader {
 public:
  XmlReader(const std::string& text, std::string where) : text_(text), where_(std::move(where)) {}

  [[noreturn]] void fail(pugi::xml_node node, const std::string& what) const {
    throwBadInput(where_ + ":" + std::to_string(lineOf(node)), "element <" + std::string(node.name()) + "> " + what);
  }

  pugi::xml_node child(pugi::xml_node parent, const char* name) const {
    pugi::xml_node node = parent.child(name);
    if (!node) fail(parent, std::string("lacks the element <") + name + ">");
    return node;
  }

  std::string text(pugi::xml_node node, const char* name) const { return node.attribute(name).value(); }

  pugi::xml_attribute required(pugi::xml_node node, const char* name) const {
    pugi::xml_attribute a = node.attribute(name);
    if (!a) fail(node, std::string("lacks the attribute ") + name);
    return a;
  }

  int integer(pugi::xml_node node, const char* name) const { return parseInt(node, name, required(node, name).value()); }
  std::optional<int> optionalInteger(pugi::xml_node node, const char* name) const {
    pugi::xml_attribute a = node.attribute(name);
    if (!a) return std::nullopt;
    return parseInt(node, name, a.value());
  }
  double number(pugi::xml_node node, const char* name) const { return parseDoubles<1>(node, name, required(node, name).value())[0]; }
  std::optional<double> optionalNumber(pugi::xml_node node, const char* name) const {
    pugi::xml_attribute a = node.attribute(name);
    if (!a) return std::nullopt;
    return parseDoubles<1>(node, name, a.value())[0];
  }
  bool boolean(pugi::xml_node node, const char* name) const {
    const std::string v = required(node, name).value();
    if (v == "true") return true;
    if (v == "false") return false;
    fail(node, std::string("attribute ") + name + ": '" + v + "' is neither true nor false");
  }
  template <size_t N>
  std::array<double, N> doubles(pugi::xml_node node, const char* name) const {
    return parseDoubles<N>(node, name, required(node, name).value());
  }
  Vec3 vec(pugi::xml_node node, const char* name) const {
    const auto v = doubles<3>(node, name);
    return {v[0], v[1], v[2]};
  }
  GeometrySource source(pugi::xml_node node) const {
    const std::string name = required(node, "source").value();
    try {
      return geometrySourceFromName(name);
    } catch (const Error&) {
      fail(node, "attribute source: unknown geometry source '" + name + "'");
    }
  }

  int lineOf(pugi::xml_node node) const { return lineAt(static_cast<size_t>(std::max<ptrdiff_t>(0, node.offset_debug()))); }
  int lineAt(size_t offset) const {
    offset = std::min(offset, text_.size());
    return 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + static_cast<ptrdiff_t>(offset), '\n'));
  }
  const std::string& where() const { return where_; }

 private:
  int parseInt(pugi::xml_node node, const char* name, const std::string& v) const {
    int out = 0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (v.empty() || ec != std::errc() || ptr != v.data() + v.size())
      fail(node, std::string("attribute ") + name + ": '" + v + "' is not an integer");
    return out;
  }
  template <size_t N>
  std::array<double, N> parseDoubles(pugi::xml_node node, const char* name, const std::string& v) const {
    std::array<double, N> out{};
    const char* p = v.data();
    const char* end = v.data() + v.size();
    for (size_t i = 0; i < N; ++i) {
      while (p < end && *p == ' ') ++p;
      const auto [next, ec] = std::from_chars(p, end, out[i]);
      if (ec != std::errc() || next == p)
        fail(node, std::string("attribute ") + name + ": '" + v + "' is not " + std::to_string(N) + " number(s)");
      p = next;
    }
    while (p < end && *p == ' ') ++p;
    if (p != end) fail(node, std::string("attribute ") + name + ": '" + v + "' has more than " + std::to_string(N) + " number(s)");
    return out;
  }

  const std::string& text_;
  std::string where_;
};

template <typename T, typename Parse>
void readGeometryValue(const XmlReader& r, pugi::xml_node instance, const char* name, std::optional<T>& value,
                       GeometrySource& source, Parse parse) {
  pugi::xml_node node = r.child(instance, name);
  source = r.source(node);
  if (node.attribute("value")) value = parse(node);
}

InstanceHeader readInstance(const XmlReader& r, pugi::xml_node node) {
  InstanceHeader in;
  in.sopInstanceUid = r.text(node, "sop-instance-uid");
  in.sopClassUid = r.text(node, "sop-class-uid");
  in.transferSyntaxUid = r.text(node, "transfer-syntax-uid");
  in.fileName = r.text(node, "file");
  in.frame = r.integer(node, "frame");
  in.instanceNumber = r.optionalInteger(node, "instance-number");
  in.acquisitionDate = r.text(node, "acquisition-date");
  in.acquisitionTime = r.text(node, "acquisition-time");
  in.contentDate = r.text(node, "content-date");
  in.contentTime = r.text(node, "content-time");
  readGeometryValue(r, node, "position", in.position, in.positionSource, [&](pugi::xml_node n) { return r.vec(n, "value"); });
  readGeometryValue(r, node, "orientation", in.orientation, in.orientationSource,
                    [&](pugi::xml_node n) { return r.doubles<6>(n, "value"); });
  readGeometryValue(r, node, "pixel-spacing", in.pixelSpacing, in.pixelSpacingSource,
                    [&](pugi::xml_node n) { return r.doubles<2>(n, "value"); });
  pugi::xml_node slice = r.child(node, "slice");
  in.sliceLocation = r.optionalNumber(slice, "location");
  in.sliceThickness = r.optionalNumber(slice, "thickness");
  in.gantryTilt = r.optionalNumber(slice, "gantry-tilt");
  pugi::xml_node pixel = r.child(node, "pixel");
  in.pixel.rows = r.integer(pixel, "rows");
  in.pixel.columns = r.integer(pixel, "columns");
  in.pixel.bitsAllocated = r.integer(pixel, "bits-allocated");
  in.pixel.bitsStored = r.integer(pixel, "bits-stored");
  in.pixel.highBit = r.integer(pixel, "high-bit");
  in.pixel.isSigned = r.boolean(pixel, "signed");
  in.pixel.samplesPerPixel = r.integer(pixel, "samples-per-pixel");
  in.pixel.photometric = r.text(pixel, "photometric");
  pugi::xml_node rescale = r.child(node, "rescale");
  in.rescale.present = r.boolean(rescale, "present");
  in.rescale.slope = r.number(rescale, "slope");
  in.rescale.intercept = r.number(rescale, "intercept");
  in.rescale.type = r.text(rescale, "type");
  pugi::xml_node window = r.child(node, "window");
  in.window.center = r.optionalNumber(window, "center");
  in.window.width = r.optionalNumber(window, "width");
  return in;
}

SeriesGeometry readGeometry(const XmlReader& r, pugi::xml_node node) {
  SeriesGeometry g;
  g.valid = r.boolean(node, "valid");
  const auto size = r.doubles<3>(node, "size");
  for (size_t i = 0; i < 3; ++i) {
    if (size[i] != static_cast<int>(size[i])) r.fail(node, "attribute size: not three integers");
    g.size[i] = static_cast<int>(size[i]);
  }
  g.spacing = r.vec(node, "spacing");
  g.origin = r.vec(node, "origin");
  g.axes = {r.vec(node, "row-axis"), r.vec(node, "column-axis"), r.vec(node, "slice-axis")};
  g.gantryTilt = r.optionalNumber(node, "gantry-tilt");
  return g;
}

GenericHeader fromDocument(const XmlReader& r, const pugi::xml_document& doc) {
  pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "series-header")
    throwBadInput(r.where() + ":" + std::to_string(r.lineOf(root)),
                  "root element is <" + std::string(root.name()) + ">, not <series-header>");
  if (r.text(root, "version") != kSeriesXmlVersion)
    r.fail(root, "attribute version: '" + r.text(root, "version") + "', this DIVITOR reads version " + kSeriesXmlVersion);
  GenericHeader h;
  h.specificCharacterSet = r.text(root, "specific-character-set");
  pugi::xml_node patient = r.child(root, "patient");
  h.patient = {r.text(patient, "id"), r.text(patient, "name"), r.text(patient, "birth-date"), r.text(patient, "sex")};
  pugi::xml_node study = r.child(root, "study");
  h.study = {r.text(study, "instance-uid"), r.text(study, "id"),          r.text(study, "date"),
             r.text(study, "time"),         r.text(study, "description"), r.text(study, "accession-number"),
             r.text(study, "referring-physician")};
  pugi::xml_node series = r.child(root, "series");
  h.series = {r.text(series, "instance-uid"), r.text(series, "modality"), r.text(series, "description"),
              r.text(series, "protocol-name"), r.text(series, "body-part-examined"), r.text(series, "date"),
              r.text(series, "time"), r.optionalInteger(series, "number")};
  pugi::xml_node equipment = r.child(root, "equipment");
  h.equipment = {r.text(equipment, "manufacturer"), r.text(equipment, "model"), r.text(equipment, "station-name"),
                 r.text(equipment, "software-versions"), r.text(equipment, "institution-name")};
  if (pugi::xml_node management = root.child("management"))
    h.management = {r.text(management, "exam-code"), r.text(management, "clinic"), r.text(management, "received-time"),
                    r.text(management, "calling-ae"), r.text(management, "arch")};
  h.geometry = readGeometry(r, r.child(root, "geometry"));
  for (pugi::xml_node in : r.child(root, "instances").children("instance")) h.instances.push_back(readInstance(r, in));
  for (pugi::xml_node e : root.child("private-elements").children("element"))
    h.privateElements[r.required(e, "tag").value()] = r.text(e, "value");
  for (pugi::xml_node w : root.child("warnings").children("warning")) h.warnings.emplace_back(w.text().get());
  return h;
}

}  // namespace

std::string seriesXmlString(const GenericHeader& header) {
  std::ostringstream out;
  toDocument(header).save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

void writeSeriesXml(const GenericHeader& header, const fs::path& path) {
  const fs::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throwIo(temp.string(), "cannot create");
    out << seriesXmlString(header);
    out.flush();
    if (!out) throwIo(temp.string(), "cannot write");
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) throwIo(path.string(), "cannot rename " + temp.string() + " into place: " + ec.message());
}

GenericHeader parseSeriesXml(const std::string& text, const std::string& where) {
  pugi::xml_document doc;
  // No whitespace conversion in attributes: a value's tabs and newlines come back as written.
  const unsigned options = pugi::parse_default & ~pugi::parse_wconv_attribute;
  const pugi::xml_parse_result result = doc.load_buffer(text.data(), text.size(), options, pugi::encoding_utf8);
  XmlReader reader(text, where);
  if (!result)
    throwBadInput(where + ":" + std::to_string(reader.lineAt(static_cast<size_t>(std::max<ptrdiff_t>(0, result.offset)))),
                  std::string("malformed XML: ") + result.description());
  return fromDocument(reader, doc);
}

GenericHeader readSeriesXml(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwIo(path.string(), "cannot open");
  std::ostringstream content;
  content << in.rdbuf();
  return parseSeriesXml(content.str(), path.string());
}

}  // namespace divitor::dicom
