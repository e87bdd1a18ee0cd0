#include "core/image/nrrd.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "core/error/error.h"
#include "core/image/gzip.h"

namespace divitor {

namespace fs = std::filesystem;

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File openFile(const fs::path& path, const char* mode) {
  File f(std::fopen(path.c_str(), mode));
  if (!f) throwIo(path.string(), std::string("cannot open for ") + (mode[0] == 'r' ? "reading" : "writing"));
  return f;
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vectorText(Vec3 v) { return "(" + number(v.x) + "," + number(v.y) + "," + number(v.z) + ")"; }

// ---------------------------------------------------------------- writing

std::string headerText(const Volume& v, const NrrdWriteOptions& options, const std::string& dataFile) {
  std::string h = "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n";
  h += "type: short\ndimension: 3\nspace: left-posterior-superior\n";
  h += "sizes: " + std::to_string(v.size[0]) + " " + std::to_string(v.size[1]) + " " + std::to_string(v.size[2]) + "\n";
  h += "space directions: " + vectorText(v.axes[0] * v.spacing.x) + " " + vectorText(v.axes[1] * v.spacing.y) + " " +
       vectorText(v.axes[2] * v.spacing.z) + "\n";
  h += "kinds: domain domain domain\nendian: little\n";
  h += std::string("encoding: ") + (options.encoding == NrrdEncoding::Gzip ? "gzip" : "raw") + "\n";
  h += "space origin: " + vectorText(v.origin) + "\n";
  h += "space units: \"mm\" \"mm\" \"mm\"\n";
  for (const auto& [key, value] : options.keyValues) h += key + ":=" + value + "\n";
  if (!dataFile.empty()) h += "data file: " + dataFile + "\n";
  return h + "\n";
}

void checkWritable(const Volume& v, const NrrdWriteOptions& options) {
  if (v.size[0] <= 0 || v.size[1] <= 0 || v.size[2] <= 0) throwUsage("writeNrrd: the volume has no voxels");
  if (v.hu.size() != v.voxelCount()) throwUsage("writeNrrd: the volume's voxel array does not match its size");
  for (const auto& [key, value] : options.keyValues)
    if (key.empty() || key.find(":=") != std::string::npos || (key + value).find_first_of("\r\n") != std::string::npos)
      throwUsage("writeNrrd: key/value '" + key + "' cannot be written in a NRRD header");
}

void put(std::FILE* f, const void* bytes, size_t n, const std::string& where) {
  if (n && std::fwrite(bytes, 1, n, f) != n) throwIo(where, "write failed");
}

void writeVoxels(const Volume& v, std::FILE* f, const std::string& where, const NrrdWriteOptions& options) {
  std::span<const int16_t> voxels(v.hu);
  std::vector<int16_t> swapped;
  if constexpr (std::endian::native == std::endian::big) {
    swapped.assign(v.hu.begin(), v.hu.end());
    for (auto& x : swapped) x = static_cast<int16_t>((static_cast<uint16_t>(x) >> 8) | (static_cast<uint16_t>(x) << 8));
    voxels = swapped;
  }
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(voxels.data()), voxels.size_bytes());
  if (options.encoding == NrrdEncoding::Gzip)
    writeGzip(bytes, f, where, {options.gzipLevel, options.threads, 1u << 20});
  else
    put(f, bytes.data(), bytes.size(), where);
}

// Writes beside the final name, then renames: a reader never sees half a file.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path path)
      : path_(std::move(path)), temp_(path_.string() + ".part" + std::to_string(::getpid())), file_(openFile(temp_, "wb")) {}
  ~AtomicFile() {
    if (file_) {
      file_.reset();
      std::error_code ec;
      fs::remove(temp_, ec);
    }
  }
  std::FILE* get() { return file_.get(); }
  const std::string where() const { return path_.string(); }
  void commit() {
    const bool flushed = std::fflush(file_.get()) == 0;
    if (std::fclose(file_.release()) != 0 || !flushed) throwIo(path_.string(), "write failed");
    std::error_code ec;
    fs::rename(temp_, path_, ec);
    if (ec) throwIo(path_.string(), "cannot rename " + temp_.string() + ": " + ec.message());
  }

 private:
  fs::path path_, temp_;
  File file_;
};

// ---------------------------------------------------------------- reading

[[noreturn]] void headerError(const fs::path& path, int line, const std::string& what) {
  throwBadInput(path.string() + ":" + std::to_string(line), what);
}

struct Header {
  std::map<std::string, std::pair<std::string, int>> fields;  // field → value, line
  std::map<std::string, std::string> keyValues;
  long dataOffset = 0;
};

// Reads header lines up to the blank line that ends it (or the end of a detached header).
Header readHeader(std::FILE* f, const fs::path& path) {
  constexpr size_t kMaxLine = 64 * 1024;
  constexpr int kMaxLines = 10000;
  Header h;
  std::string line;
  int number = 0;
  auto nextLine = [&]() -> bool {
    line.clear();
    int c;
    while ((c = std::getc(f)) != EOF && c != '\n') {
      if (c == '\0') headerError(path, number + 1, "binary data in the header (NUL byte)");
      if (line.size() >= kMaxLine) headerError(path, number + 1, "header line longer than 64 KiB");
      line += static_cast<char>(c);
    }
    if (c == EOF && line.empty()) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++number;
    return true;
  };
  if (!nextLine()) headerError(path, 1, "empty file: not a NRRD file");
  if (line.size() != 8 || line.compare(0, 7, "NRRD000") != 0 || line[7] < '1' || line[7] > '5')
    headerError(path, 1, "not a NRRD file (first line is not NRRD0001..NRRD0005)");
  while (nextLine()) {
    if (line.empty()) break;
    if (number > kMaxLines) headerError(path, number, "more than 10000 header lines");
    if (line[0] == '#') continue;
    if (const auto kv = line.find(":="); kv != std::string::npos && kv < line.find(": ")) {
      h.keyValues[line.substr(0, kv)] = line.substr(kv + 2);
      continue;
    }
    const auto colon = line.find(": ");
    if (colon == std::string::npos || colon == 0) headerError(path, number, "not a 'field: value' line: '" + line.substr(0, 80) + "'");
    std::string field = line.substr(0, colon);
    std::transform(field.begin(), field.end(), field.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (field == "datafile") field = "data file";
    if (field == "spacedirections") field = "space directions";
    if (field == "spaceorigin") field = "space origin";
    if (h.fields.count(field)) headerError(path, number, "field '" + field + "' given twice");
    h.fields[field] = {line.substr(colon + 2), number};
  }
  h.dataOffset = std::ftell(f);
  return h;
}

const std::set<std::string> kIgnoredFields = {"content",    "space units", "measurement frame", "labels",  "units",
                                              "centers",    "centerings",  "thicknesses",       "min",     "max",
                                              "old min",    "oldmin",      "old max",           "oldmax",  "sample units",
                                              "sampleunits", "axis mins",  "axismins",          "axis maxs", "axismaxs",
                                              "space dimension", "number", "spacings"};
const std::set<std::string> kUsedFields = {"type",          "dimension", "sizes",       "space",     "space directions",
                                           "space origin",  "kinds",     "endian",      "encoding",  "data file",
                                           "line skip",     "lineskip",  "byte skip",   "byteskip"};

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// "(a,b,c)" with optional spaces.
std::optional<Vec3> parseVector(const std::string& text) {
  std::string s;
  for (char c : text)
    if (c != ' ' && c != '\t') s += c;
  if (s.size() < 7 || s.front() != '(' || s.back() != ')') return std::nullopt;
  Vec3 v;
  const char* p = s.c_str() + 1;
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p || !std::isfinite(v[i])) return std::nullopt;
    p = end;
    if (*p != (i < 2 ? ',' : ')')) return std::nullopt;
    ++p;
  }
  if (*p != '\0') return std::nullopt;
  return v;
}

std::vector<std::string> splitVectors(const std::string& s) {
  std::vector<std::string> out;
  std::string current;
  int depth = 0;
  for (char c : s) {
    if (c == '(') ++depth;
    if (depth == 0 && (c == ' ' || c == '\t')) {
      if (!current.empty()) out.push_back(current), current.clear();
      continue;
    }
    current += c;
    if (c == ')') --depth;
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

class FieldReader {
 public:
  FieldReader(const Header& h, const fs::path& path) : h_(h), path_(path) {}
  bool has(const std::string& f) const { return h_.fields.count(f) > 0; }
  int line(const std::string& f) const { return has(f) ? h_.fields.at(f).second : 1; }
  const std::string& required(const std::string& f) const {
    const auto it = h_.fields.find(f);
    if (it == h_.fields.end()) headerError(path_, 1, "required field '" + f + "' is missing");
    return it->second.first;
  }
  [[noreturn]] void fail(const std::string& f, const std::string& what) const { headerError(path_, line(f), f + ": " + what); }

 private:
  const Header& h_;
  const fs::path& path_;
};

struct Layout {
  Volume geometry;  // without voxels
  bool gzip = false, bigEndian = false;
  fs::path dataFile;  // empty: attached
};

Layout parseLayout(const Header& h, const fs::path& path) {
  const FieldReader r(h, path);
  for (const auto& [field, value] : h.fields)
    if (!kIgnoredFields.count(field) && !kUsedFields.count(field))
      headerError(path, value.second, "unknown field '" + field + "'");
  const std::set<std::string> shortTypes = {"short", "short int", "signed short", "signed short int", "int16", "int16_t"};
  if (!shortTypes.count(r.required("type"))) r.fail("type", "'" + r.required("type") + "' is not supported (only signed 16-bit)");
  if (r.required("dimension") != "3") r.fail("dimension", "must be 3");
  Layout out;
  Volume& v = out.geometry;
  const auto sizes = words(r.required("sizes"));
  if (sizes.size() != 3) r.fail("sizes", "needs 3 values");
  for (int a = 0; a < 3; ++a) {
    char* end = nullptr;
    const long n = std::strtol(sizes[a].c_str(), &end, 10);
    if (*end != '\0' || n < 1 || n > (1 << 20)) r.fail("sizes", "'" + sizes[a] + "' is not a size in 1..1048576");
    v.size[a] = static_cast<int>(n);
  }
  const std::string space = r.required("space");
  const bool ras = space == "right-anterior-superior" || space == "RAS";
  if (!ras && space != "left-posterior-superior" && space != "LPS")
    r.fail("space", "'" + space + "' is not supported (left-posterior-superior or right-anterior-superior)");
  const auto directions = splitVectors(r.required("space directions"));
  if (directions.size() != 3) r.fail("space directions", "needs 3 vectors");
  for (int a = 0; a < 3; ++a) {
    const auto d = parseVector(directions[a]);
    if (!d) r.fail("space directions", "'" + directions[a] + "' is not a vector (x,y,z)");
    v.spacing[a] = norm(*d);
    if (!(v.spacing[a] > 0)) r.fail("space directions", "axis " + std::to_string(a) + " has zero length");
    v.axes[a] = *d / v.spacing[a];
  }
  const auto origin = parseVector(r.required("space origin"));
  if (!origin) r.fail("space origin", "not a vector (x,y,z)");
  v.origin = *origin;
  if (ras) {
    v.origin.x = -v.origin.x, v.origin.y = -v.origin.y;
    for (auto& axis : v.axes) axis.x = -axis.x, axis.y = -axis.y;
  }
  if (r.has("kinds")) {
    const auto kinds = words(r.required("kinds"));
    if (kinds.size() != 3 || std::any_of(kinds.begin(), kinds.end(), [](const std::string& k) { return k != "domain" && k != "space"; }))
      r.fail("kinds", "three spatial axes (domain or space) expected");
  }
  for (const char* skip : {"line skip", "lineskip", "byte skip", "byteskip"})
    if (r.has(skip) && r.required(skip) != "0") r.fail(skip, "skipping is not supported");
  const std::string encoding = r.required("encoding");
  if (encoding == "gzip" || encoding == "gz") out.gzip = true;
  else if (encoding != "raw") r.fail("encoding", "'" + encoding + "' is not supported (raw or gzip)");
  const std::string endian = r.required("endian");
  if (endian != "little" && endian != "big") r.fail("endian", "must be little or big");
  out.bigEndian = endian == "big";
  if (r.has("data file")) {
    const std::string name = r.required("data file");
    if (name.empty() || name.find('%') != std::string::npos || name.rfind("LIST", 0) == 0)
      r.fail("data file", "only a single file name is supported");
    out.dataFile = fs::path(name).is_absolute() ? fs::path(name) : path.parent_path() / name;
  }
  return out;
}

std::vector<uint8_t> readRest(std::FILE* f, const std::string& where, size_t limit) {
  std::vector<uint8_t> bytes;
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    bytes.insert(bytes.end(), buf, buf + n);
    if (bytes.size() > limit) throwBadInput(where, "more data than the header declares");
  }
  if (std::ferror(f)) throwIo(where, "read failed");
  return bytes;
}

// Allocates only once the data is known to be able to fill the declared size.
void readVoxels(std::FILE* f, const std::string& where, const Layout& layout, Volume& v) {
  const size_t bytes = v.voxelCount() * sizeof(int16_t);
  if (layout.gzip) {
    // Deflate expands at most ~1032:1; a header declaring more than that of the data is lying.
    const auto compressed = readRest(f, where, std::numeric_limits<size_t>::max() / 2);
    if (bytes / 1032 > compressed.size() + 1024)
      throwBadInput(where, "the header declares " + std::to_string(bytes) + " bytes, more than " +
                               std::to_string(compressed.size()) + " bytes of gzip can hold");
    v.hu.resize(v.voxelCount());
    gunzipInto(compressed, std::span<uint8_t>(reinterpret_cast<uint8_t*>(v.hu.data()), bytes), where);
  } else {
    const long start = std::ftell(f);
    if (start < 0 || std::fseek(f, 0, SEEK_END) != 0) throwIo(where, "cannot seek");
    const long end = std::ftell(f);
    if (end < start || std::fseek(f, start, SEEK_SET) != 0) throwIo(where, "cannot seek");
    const auto available = static_cast<size_t>(end - start);
    if (available < bytes)
      throwBadInput(where, "data ends after " + std::to_string(available) + " of " + std::to_string(bytes) + " bytes");
    if (available > bytes)
      throwBadInput(where, "more data (" + std::to_string(available) + " bytes) than the " + std::to_string(bytes) +
                               " bytes the header declares");
    v.hu.resize(v.voxelCount());
    if (std::fread(v.hu.data(), 1, bytes, f) != bytes) throwIo(where, "read failed");
  }
  if ((std::endian::native == std::endian::big) != layout.bigEndian)
    for (auto& x : v.hu) x = static_cast<int16_t>((static_cast<uint16_t>(x) >> 8) | (static_cast<uint16_t>(x) << 8));
}

}  // namespace

void writeNrrd(const Volume& volume, const fs::path& path, const NrrdWriteOptions& options) {
  checkWritable(volume, options);
  if (!options.detached) {
    AtomicFile out(path);
    const std::string header = headerText(volume, options, "");
    put(out.get(), header.data(), header.size(), out.where());
    writeVoxels(volume, out.get(), out.where(), options);
    out.commit();
    return;
  }
  fs::path data = path;
  data.replace_extension(options.encoding == NrrdEncoding::Gzip ? ".raw.gz" : ".raw");
  {
    AtomicFile out(data);
    writeVoxels(volume, out.get(), out.where(), options);
    out.commit();
  }
  AtomicFile out(path);
  const std::string header = headerText(volume, options, data.filename().string());
  put(out.get(), header.data(), header.size(), out.where());
  out.commit();
}

NrrdFile readNrrd(const fs::path& path) {
  File f = openFile(path, "rb");
  const Header header = readHeader(f.get(), path);
  const Layout layout = parseLayout(header, path);
  NrrdFile result;
  result.keyValues = header.keyValues;
  result.volume = layout.geometry;
  if (result.volume.voxelCount() > (size_t{1} << 33)) throwBadInput(path.string(), "the header declares more than 2^33 voxels");
  if (layout.dataFile.empty()) {
    readVoxels(f.get(), path.string(), layout, result.volume);
    return result;
  }
  f.reset();
  File data = openFile(layout.dataFile, "rb");
  readVoxels(data.get(), layout.dataFile.string(), layout, result.volume);
  return result;
}

}  // namespace divitor
