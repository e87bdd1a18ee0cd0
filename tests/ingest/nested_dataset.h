#pragma once
// Hand-made DICOM files with private sequences nested N deep (the stack-overflow attack: 8,000
// levels in ~420 KB overflowed DCMTK's recursive parser), in every encoding the bounds
// scanner follows: explicit / implicit VR, little / big endian, defined / undefined lengths,
// and UN of undefined length (read as implicit little endian inside). Each level is an item
// holding a private creator (0009,0010) "DIVITOR" and the next (0009,1010) sequence.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace divitor::ingest::testing {

struct NestedSpec {
  int depth = 10;
  bool explicitVr = true, littleEndian = true;
  bool definedLengths = false;
  bool unknownVr = false;  // the outermost sequence is UN of undefined length (explicit VR only)
  std::string sopClassUid = "1.2.840.10008.5.1.4.1.1.7";
  std::string sopInstanceUid = "1.2.826.0.1.3680043.10.77.1.1";
  std::string studyUid = "1.2.826.0.1.3680043.10.77", seriesUid = "1.2.826.0.1.3680043.10.77.1";
  std::string transferSyntax() const {
    if (!explicitVr) return "1.2.840.10008.1.2";
    return littleEndian ? "1.2.840.10008.1.2.1" : "1.2.840.10008.1.2.2";
  }
};

namespace detail {

struct Enc {
  bool explicitVr, littleEndian;
};

inline void u16(std::string& out, std::uint32_t v, bool le) {
  if (le) out += {static_cast<char>(v & 0xFF), static_cast<char>((v >> 8) & 0xFF)};
  else out += {static_cast<char>((v >> 8) & 0xFF), static_cast<char>(v & 0xFF)};
}
inline void u32(std::string& out, std::uint32_t v, bool le) {
  if (le) {
    u16(out, v & 0xFFFF, true);
    u16(out, v >> 16, true);
  } else {
    u16(out, v >> 16, false);
    u16(out, v & 0xFFFF, false);
  }
}
inline void tag(std::string& out, std::uint32_t group, std::uint32_t element, bool le) {
  u16(out, group, le);
  u16(out, element, le);
}
// An element header; long VRs (SQ, UN, OB...) take the 4-byte length form.
inline void header(std::string& out, std::uint32_t g, std::uint32_t e, const char* vr, std::uint32_t length, Enc enc) {
  tag(out, g, e, enc.littleEndian);
  if (!enc.explicitVr) return u32(out, length, enc.littleEndian);
  out += vr;
  const std::string v = vr;
  if (v == "SQ" || v == "UN" || v == "OB" || v == "OW") {
    out += std::string(2, '\0');
    u32(out, length, enc.littleEndian);
  } else {
    u16(out, length, enc.littleEndian);
  }
}
inline void text(std::string& out, std::uint32_t g, std::uint32_t e, const char* vr, std::string value, Enc enc) {
  if (value.size() % 2) value += (std::string(vr) == "UI" ? '\0' : ' ');
  header(out, g, e, vr, static_cast<std::uint32_t>(value.size()), enc);
  out += value;
}
inline std::uint32_t headerSize(const char* vr, Enc enc) {
  if (!enc.explicitVr) return 8;
  const std::string v = vr;
  return (v == "SQ" || v == "UN" || v == "OB" || v == "OW") ? 12 : 8;
}

}  // namespace detail

// The dataset bytes: SOP class and instance, the nested private sequence, study and series.
inline std::string nestedDatasetBytes(const NestedSpec& s) {
  using namespace detail;
  const Enc outer{s.explicitVr, s.littleEndian};
  const Enc inner = s.unknownVr ? Enc{false, true} : outer;  // what the levels are encoded in
  const std::string creator = "DIVITOR ";
  std::string out;
  text(out, 0x0008, 0x0016, "UI", s.sopClassUid, outer);
  text(out, 0x0008, 0x0018, "UI", s.sopInstanceUid, outer);
  text(out, 0x0009, 0x0010, "LO", creator, outer);
  // Level k (0 outermost) is a sequence holding one item; the item holds the creator and,
  // below the last level, the next sequence. Defined lengths are computed inside out.
  const std::uint32_t creatorBytes = headerSize("LO", inner) + static_cast<std::uint32_t>(creator.size());
  std::vector<std::uint32_t> itemLength(static_cast<std::size_t>(s.depth));
  std::uint32_t below = 0;  // bytes of the sequence element below the current item
  for (int k = s.depth - 1; k >= 0; --k) {
    itemLength[static_cast<std::size_t>(k)] = creatorBytes + below;
    below = headerSize("SQ", inner) + 8 + itemLength[static_cast<std::size_t>(k)];
  }
  const std::uint32_t undefined = 0xFFFFFFFFu;
  for (int k = 0; k < s.depth; ++k) {
    const Enc enc = k == 0 ? outer : inner;
    const bool un = k == 0 && s.unknownVr;
    const std::uint32_t item = itemLength[static_cast<std::size_t>(k)];
    header(out, 0x0009, 0x1010, un ? "UN" : "SQ", s.definedLengths && !un ? 8 + item : undefined, enc);
    tag(out, 0xFFFE, 0xE000, inner.littleEndian);
    u32(out, s.definedLengths ? item : undefined, inner.littleEndian);
    text(out, 0x0009, 0x0010, "LO", creator, inner);
  }
  for (int k = s.depth - 1; k >= 0; --k) {
    const bool un = k == 0 && s.unknownVr;
    if (!s.definedLengths) {
      tag(out, 0xFFFE, 0xE00D, inner.littleEndian);
      u32(out, 0, inner.littleEndian);
    }
    if (!s.definedLengths || un) {
      tag(out, 0xFFFE, 0xE0DD, inner.littleEndian);
      u32(out, 0, inner.littleEndian);
    }
  }
  text(out, 0x0020, 0x000D, "UI", s.studyUid, outer);
  text(out, 0x0020, 0x000E, "UI", s.seriesUid, outer);
  return out;
}

// A Part 10 file: preamble, "DICM", the meta group (explicit VR little endian), the dataset.
inline std::filesystem::path writeNestedDataset(const NestedSpec& s, const std::filesystem::path& file) {
  using namespace detail;
  const Enc meta{true, true};
  std::string group;
  group += std::string("\x02\x00\x01\x00", 4) + "OB" + std::string(2, '\0');
  u32(group, 2, true);
  group += std::string("\x00\x01", 2);
  text(group, 0x0002, 0x0002, "UI", s.sopClassUid, meta);
  text(group, 0x0002, 0x0003, "UI", s.sopInstanceUid, meta);
  text(group, 0x0002, 0x0010, "UI", s.transferSyntax(), meta);
  text(group, 0x0002, 0x0012, "UI", "1.2.826.0.1.3680043.10.77.9", meta);
  std::string out(128, '\0');
  out += "DICM";
  header(out, 0x0002, 0x0000, "UL", 4, meta);
  u32(out, static_cast<std::uint32_t>(group.size()), true);
  out += group;
  out += nestedDatasetBytes(s);
  std::ofstream(file, std::ios::binary) << out;
  return file;
}

}  // namespace divitor::ingest::testing
