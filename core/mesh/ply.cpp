#include "core/mesh/ply.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/mesh/binary_io.h"
#include "core/mesh/normals.h"
#include "core/mesh/text_tokens.h"

namespace divitor {

namespace {

// ---------------------------------------------------------------- writing

void appendScalar(std::string& out, PlyEncoding enc, double v, bool asDouble) {
  if (enc == PlyEncoding::Ascii) {
    out += meshio::exactDecimal(asDouble ? v : meshio::roundToFloat(v));
    out += ' ';
  } else if (asDouble) {
    meshio::appendLittleEndian(out, v);
  } else {
    meshio::appendLittleEndian(out, static_cast<float>(v));
  }
}

void appendInt(std::string& out, PlyEncoding enc, int32_t v) {
  if (enc == PlyEncoding::Ascii) {
    out += std::to_string(v);
    out += ' ';
  } else {
    meshio::appendLittleEndian(out, v);
  }
}

void endRecord(std::string& out, PlyEncoding enc) {
  if (enc != PlyEncoding::Ascii) return;
  if (!out.empty() && out.back() == ' ') out.back() = '\n';
  else out += '\n';
}

std::string header(PlyEncoding enc, size_t vertices, std::optional<size_t> faces, bool normals, bool labels,
                   bool asDouble) {
  const char* real = asDouble ? "double" : "float";
  std::string h = "ply\nformat ";
  h += enc == PlyEncoding::Ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
  h += "comment written by DIVITOR, millimetres\n";
  h += "element vertex " + std::to_string(vertices) + "\n";
  for (const char* p : {"x", "y", "z"}) h += std::string("property ") + real + " " + p + "\n";
  if (normals)
    for (const char* p : {"nx", "ny", "nz"}) h += std::string("property ") + real + " " + p + "\n";
  if (labels) h += "property int label\n";
  if (faces) {
    h += "element face " + std::to_string(*faces) + "\n";
    h += "property list uchar int vertex_indices\n";
  }
  h += "end_header\n";
  return h;
}

std::string vertexBytes(const std::vector<Vec3>& points, const std::vector<Vec3>* normals,
                        const std::vector<int32_t>* labels, const PlyWriteOptions& o) {
  std::string out;
  for (size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) appendScalar(out, o.encoding, points[i][k], o.doublePrecision);
    if (normals)
      for (int k = 0; k < 3; ++k) appendScalar(out, o.encoding, (*normals)[i][k], o.doublePrecision);
    if (labels) appendInt(out, o.encoding, (*labels)[i]);
    endRecord(out, o.encoding);
  }
  return out;
}

// ---------------------------------------------------------------- reading

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Scalar> scalarNamed(std::string_view n) {
  if (n == "char" || n == "int8") return Scalar::Int8;
  if (n == "uchar" || n == "uint8") return Scalar::UInt8;
  if (n == "short" || n == "int16") return Scalar::Int16;
  if (n == "ushort" || n == "uint16") return Scalar::UInt16;
  if (n == "int" || n == "int32") return Scalar::Int32;
  if (n == "uint" || n == "uint32") return Scalar::UInt32;
  if (n == "float" || n == "float32") return Scalar::Float32;
  if (n == "double" || n == "float64") return Scalar::Float64;
  return std::nullopt;
}

size_t sizeOf(Scalar s) {
  switch (s) {
    case Scalar::Int8:
    case Scalar::UInt8: return 1;
    case Scalar::Int16:
    case Scalar::UInt16: return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
  }
  return 1;
}

bool isInteger(Scalar s) { return s != Scalar::Float32 && s != Scalar::Float64; }

struct Property {
  std::string name;
  Scalar type = Scalar::Float32;
  bool isList = false;
  Scalar countType = Scalar::UInt8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  size_t headerLine = 0;
};

enum class Format { Ascii, Little, Big };

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  size_t bodyOffset = 0;
  size_t bodyLine = 0;
};

Header parseHeader(std::string_view bytes, const std::string& where) {
  Header h;
  size_t pos = 0, line = 0;
  bool sawFormat = false;
  auto fail = [&](const std::string& what) { throwBadInput(where + ":" + std::to_string(line), what); };
  for (;;) {
    ++line;
    if (pos >= bytes.size()) fail("header ends without 'end_header'");
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) fail("header ends without 'end_header'");
    std::string_view text = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    meshio::TextTokens tok(text, where, line);
    const std::string_view word = tok.next();
    if (line == 1) {
      if (word != "ply") throwBadInput(where, "not a PLY file (no 'ply' magic line)");
      continue;
    }
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      const std::string_view f = tok.expect("format name");
      if (f == "ascii") h.format = Format::Ascii;
      else if (f == "binary_little_endian") h.format = Format::Little;
      else if (f == "binary_big_endian") h.format = Format::Big;
      else fail("unknown PLY format '" + std::string(f.substr(0, 40)) + "'");
      if (tok.expect("format version") != "1.0") fail("unsupported PLY version");
      sawFormat = true;
    } else if (word == "element") {
      Element e;
      e.name = std::string(tok.expect("element name"));
      const long long n = tok.integer("element count");
      if (n < 0) fail("element " + e.name + ": negative count");
      e.count = static_cast<uint64_t>(n);
      e.headerLine = line;
      h.elements.push_back(std::move(e));
    } else if (word == "property") {
      if (h.elements.empty()) fail("property before any element");
      Property p;
      const std::string_view t = tok.expect("property type");
      if (t == "list") {
        p.isList = true;
        const auto ct = scalarNamed(tok.expect("list count type"));
        const auto it = scalarNamed(tok.expect("list item type"));
        if (!ct || !it || !isInteger(*ct)) fail("bad list property types");
        p.countType = *ct;
        p.type = *it;
      } else {
        const auto st = scalarNamed(t);
        if (!st) fail("unknown property type '" + std::string(t.substr(0, 40)) + "'");
        p.type = *st;
      }
      p.name = std::string(tok.expect("property name"));
      h.elements.back().properties.push_back(std::move(p));
    } else if (word == "end_header") {
      break;
    } else {
      fail("unknown header keyword '" + std::string(word.substr(0, 40)) + "'");
    }
    if (line > 10000) fail("header longer than 10000 lines");
  }
  if (!sawFormat) throwBadInput(where, "PLY header has no 'format' line");
  h.bodyOffset = pos;
  h.bodyLine = line + 1;
  return h;
}

// One value source for the body, ASCII tokens or binary scalars.
class BodyReader {
 public:
  BodyReader(std::string_view bytes, const Header& h, const std::string& where)
      : format_(h.format),
        binary_(bytes, where, h.bodyOffset),
        text_(bytes.substr(h.bodyOffset), where, h.bodyLine),
        where_(where) {}

  double value(Scalar type, const char* what) {
    if (format_ == Format::Ascii) {
      if (isInteger(type)) return static_cast<double>(text_.integer(what));
      return text_.number(what);
    }
    const bool big = format_ == Format::Big;
    switch (type) {
      case Scalar::Int8: return binary_.read<int8_t>(big, what);
      case Scalar::UInt8: return binary_.read<uint8_t>(big, what);
      case Scalar::Int16: return binary_.read<int16_t>(big, what);
      case Scalar::UInt16: return binary_.read<uint16_t>(big, what);
      case Scalar::Int32: return binary_.read<int32_t>(big, what);
      case Scalar::UInt32: return binary_.read<uint32_t>(big, what);
      case Scalar::Float32: return binary_.read<float>(big, what);
      case Scalar::Float64: return binary_.read<double>(big, what);
    }
    return 0;
  }

  // Where the next value starts, for messages.
  std::string where() {
    if (format_ == Format::Ascii) return text_.whereNext();
    return where_ + ": byte offset " + std::to_string(binary_.offset());
  }
  [[noreturn]] void fail(const std::string& what) const {
    if (format_ == Format::Ascii) text_.fail(what);
    throwBadInput(where_, "at byte offset " + std::to_string(binary_.offset()) + ": " + what);
  }

  // Bytes (binary) or characters (ASCII) left: bounds declared counts before allocating.
  size_t remaining() const { return format_ == Format::Ascii ? text_remaining_hint_ : binary_.remaining(); }
  void setTextSize(size_t n) { text_remaining_hint_ = n; }
  bool ascii() const { return format_ == Format::Ascii; }

 private:
  Format format_;
  meshio::ByteCursor binary_;
  meshio::TextTokens text_;
  std::string where_;
  size_t text_remaining_hint_ = 0;
};

// Smallest number of bytes one record can take: refuses counts the file cannot hold.
uint64_t minimumRecordSize(const Element& e, bool ascii) {
  uint64_t n = 0;
  for (const Property& p : e.properties) n += ascii ? 2 : (p.isList ? sizeOf(p.countType) : sizeOf(p.type));
  return std::max<uint64_t>(n, 1);
}

int findProperty(const Element& e, std::string_view name) {
  for (size_t i = 0; i < e.properties.size(); ++i)
    if (e.properties[i].name == name && !e.properties[i].isList) return static_cast<int>(i);
  return -1;
}

void readVertices(BodyReader& in, const Element& e, PlyContent& out) {
  const int ix = findProperty(e, "x"), iy = findProperty(e, "y"), iz = findProperty(e, "z");
  if (ix < 0 || iy < 0 || iz < 0) in.fail("vertex element lacks x, y or z");
  const int inx = findProperty(e, "nx"), iny = findProperty(e, "ny"), inz = findProperty(e, "nz");
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  const int ilabel = findProperty(e, "label");
  const auto n = static_cast<size_t>(e.count);
  out.mesh.vertices.resize(n);
  if (normals) out.normals.resize(n);
  if (ilabel >= 0) out.mesh.labels.resize(n);
  std::vector<double> values(e.properties.size());
  for (size_t v = 0; v < n; ++v) {
    const std::string at = in.where();
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (p.isList) {
        const double count = in.value(p.countType, "list count");
        if (count < 0 || count > static_cast<double>(in.remaining())) in.fail("vertex list count " + std::to_string(count) + " is impossible");
        for (long long i = 0; i < static_cast<long long>(count); ++i) in.value(p.type, "list item");
      } else {
        values[k] = in.value(p.type, p.name.c_str());
      }
    }
    const Vec3 p{values[static_cast<size_t>(ix)], values[static_cast<size_t>(iy)], values[static_cast<size_t>(iz)]};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throwBadInput(at, "vertex " + std::to_string(v) + ": non-finite coordinate");
    out.mesh.vertices[v] = p;
    if (normals) {
      const Vec3 q{values[static_cast<size_t>(inx)], values[static_cast<size_t>(iny)], values[static_cast<size_t>(inz)]};
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        throwBadInput(at, "vertex " + std::to_string(v) + ": non-finite normal");
      out.normals[v] = q;
    }
    if (ilabel >= 0) {
      const double label = values[static_cast<size_t>(ilabel)];
      if (!(label >= INT32_MIN && label <= INT32_MAX)) throwBadInput(at, "vertex " + std::to_string(v) + ": label out of range");
      out.mesh.labels[v] = static_cast<int32_t>(label);
    }
  }
}

void readFaces(BodyReader& in, const Element& e, PlyContent& out) {
  int list = -1;
  for (size_t i = 0; i < e.properties.size(); ++i)
    if (e.properties[i].isList && (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index"))
      list = static_cast<int>(i);
  if (list < 0) in.fail("face element lacks a 'vertex_indices' list");
  if (!isInteger(e.properties[static_cast<size_t>(list)].type)) in.fail("face indices are not integers");
  out.hasFaces = true;
  out.mesh.triangles.reserve(static_cast<size_t>(e.count));
  std::vector<int64_t> corners;
  for (uint64_t f = 0; f < e.count; ++f) {
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (!p.isList) {
        in.value(p.type, p.name.c_str());
        continue;
      }
      const std::string at = in.where();
      const double count = in.value(p.countType, "face corner count");
      if (count < 0 || count > static_cast<double>(in.remaining()))
        throwBadInput(at, "face " + std::to_string(f) + ": impossible corner count " + std::to_string(static_cast<long long>(count)));
      const auto n = static_cast<size_t>(count);
      if (static_cast<int>(k) != list) {
        for (size_t i = 0; i < n; ++i) in.value(p.type, "list item");
        continue;
      }
      if (n < 3) throwBadInput(at, "face " + std::to_string(f) + " has " + std::to_string(n) + " corners (3 or more needed)");
      corners.resize(n);
      for (size_t i = 0; i < n; ++i) {
        const double idx = in.value(p.type, "face index");
        if (idx < 0 || idx > static_cast<double>(UINT32_MAX - 1))
          throwBadInput(at, "face " + std::to_string(f) + ": vertex index " + std::to_string(static_cast<long long>(idx)) + " out of range");
        corners[i] = static_cast<int64_t>(idx);
      }
      // Polygons as fans; indices are checked against the vertex count at the end.
      for (size_t i = 1; i + 1 < n; ++i)
        out.mesh.triangles.push_back({static_cast<uint32_t>(corners[0]), static_cast<uint32_t>(corners[i]),
                                      static_cast<uint32_t>(corners[i + 1])});
    }
  }
}

void skipElement(BodyReader& in, const Element& e) {
  for (uint64_t r = 0; r < e.count; ++r)
    for (const Property& p : e.properties) {
      if (!p.isList) {
        in.value(p.type, p.name.c_str());
        continue;
      }
      const double count = in.value(p.countType, "list count");
      if (count < 0 || count > static_cast<double>(in.remaining())) in.fail("impossible list count in element " + e.name);
      for (long long i = 0; i < static_cast<long long>(count); ++i) in.value(p.type, "list item");
    }
}

}  // namespace

std::string plyBytes(const Mesh& mesh, const PlyWriteOptions& o) {
  const bool labels = mesh.hasLabels();
  if (labels && mesh.labels.size() != mesh.vertices.size()) throwUsage("writePly: labels must have one entry per vertex");
  const std::vector<Vec3> normals = o.normals ? vertexNormals(mesh) : std::vector<Vec3>{};
  std::string out = header(o.encoding, mesh.vertices.size(), mesh.triangles.size(), o.normals, labels, o.doublePrecision);
  out += vertexBytes(mesh.vertices, o.normals ? &normals : nullptr, labels ? &mesh.labels : nullptr, o);
  for (const Triangle& t : mesh.triangles) {
    if (o.encoding == PlyEncoding::Ascii) {
      out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
    } else {
      out += static_cast<char>(3);
      for (uint32_t i : t) meshio::appendLittleEndian(out, static_cast<int32_t>(i));
    }
  }
  return out;
}

std::string plyPointBytes(const PointCloud& cloud, const PlyWriteOptions& o) {
  const bool normals = !cloud.normals.empty();
  if (normals && cloud.normals.size() != cloud.points.size()) throwUsage("writePlyPoints: one normal per point");
  std::string out = header(o.encoding, cloud.points.size(), std::nullopt, normals, false, o.doublePrecision);
  out += vertexBytes(cloud.points, normals ? &cloud.normals : nullptr, nullptr, o);
  return out;
}

void writePly(const Mesh& mesh, const std::filesystem::path& path, const PlyWriteOptions& options) {
  meshio::writeWholeFile(path, plyBytes(mesh, options));
}

void writePlyPoints(const PointCloud& cloud, const std::filesystem::path& path, const PlyWriteOptions& options) {
  meshio::writeWholeFile(path, plyPointBytes(cloud, options));
}

PlyContent parsePly(std::string_view bytes, const std::string& where) {
  const Header h = parseHeader(bytes, where);
  BodyReader in(bytes, h, where);
  const bool ascii = h.format == Format::Ascii;
  in.setTextSize(bytes.size() - h.bodyOffset);
  // Every declared record needs at least a few bytes: a count that the file cannot hold
  // is refused before anything is allocated.
  uint64_t needed = 0;
  for (const Element& e : h.elements) {
    const uint64_t per = minimumRecordSize(e, ascii);
    const uint64_t avail = bytes.size() - h.bodyOffset;
    if (e.count > avail / per || needed + e.count * per > avail + (ascii ? 1 : 0))
      throwBadInput(where + ":" + std::to_string(e.headerLine),
                    "element " + e.name + " declares " + std::to_string(e.count) + " records, more than the " +
                        std::to_string(avail) + " bytes after the header can hold");
    needed += e.count * per;
  }
  PlyContent out;
  bool sawVertices = false;
  for (const Element& e : h.elements) {
    if (e.name == "vertex" && !sawVertices) {
      readVertices(in, e, out);
      sawVertices = true;
    } else if (e.name == "face" && !out.hasFaces) {
      readFaces(in, e, out);
    } else {
      skipElement(in, e);
    }
  }
  if (!sawVertices) throwBadInput(where, "PLY has no vertex element");
  for (size_t f = 0; f < out.mesh.triangles.size(); ++f)
    for (uint32_t i : out.mesh.triangles[f])
      if (i >= out.mesh.vertices.size())
        throwBadInput(where, "face triangle " + std::to_string(f) + ": vertex index " + std::to_string(i) +
                                 " out of range (" + std::to_string(out.mesh.vertices.size()) + " vertices)");
  return out;
}

PlyContent readPly(const std::filesystem::path& path) { return parsePly(meshio::readWholeFile(path), path.string()); }

}  // namespace divitor
