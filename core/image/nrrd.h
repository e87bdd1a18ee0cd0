#pragma once
// NRRD files of a Volume (teem's format, read by 3D Slicer and ITK): 3-D, type short,
// little endian, `space: left-posterior-superior`, `space directions` = axes × spacing,
// `space origin`, `kinds: domain domain domain`, gzip or raw encoding, the header
// attached (.nrrd) or detached (.nhdr beside a .raw/.raw.gz data file).
// Spec: http://teem.sourceforge.net/nrrd/format.html
#include <filesystem>
#include <map>
#include <string>

#include "core/image/volume.h"

namespace divitor {

enum class NrrdEncoding { Gzip, Raw };

struct NrrdWriteOptions {
  NrrdEncoding encoding = NrrdEncoding::Gzip;
  // Header in `path` (use .nhdr), data in a file beside it named after it with .raw or
  // .raw.gz, referenced by a relative `data file:` field.
  bool detached = false;
  int gzipLevel = 1;  // 1 = fastest; the volumes are noisy CT, higher levels gain little
  int threads = 2;    // compressing threads
  // Extra "key:=value" lines (keys and values must not hold newlines; keys no ":=").
  std::map<std::string, std::string> keyValues;
};

// Writes the volume; the files appear complete or not at all (written beside, then renamed).
// Throws Io on a write failure, Usage for a volume without voxels or bad key/values.
void writeNrrd(const Volume& volume, const std::filesystem::path& path, const NrrdWriteOptions& options = {});

struct NrrdFile {
  Volume volume;
  std::map<std::string, std::string> keyValues;
};

// Reads a 3-D signed 16-bit NRRD with a space of LPS or RAS (converted to LPS), raw or
// gzip, attached or detached: our own files, and those of tools writing the same kind. Header errors throw BadInput "FILE:LINE: what";
// data errors BadInput naming the data file.
NrrdFile readNrrd(const std::filesystem::path& path);

}  // namespace divitor
