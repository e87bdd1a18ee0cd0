#include "core/ingest/dataset_bounds.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctag.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <sys/stat.h>
#include <zlib.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error/error.h"

namespace divitor::ingest {

namespace {

constexpr std::uint32_t kUndefinedLength = 0xFFFFFFFFu;
constexpr std::uint64_t kOpen = ~std::uint64_t{0};  // a container closed by a delimiter (or the end)
constexpr std::uint32_t kItem = 0xFFFEE000u, kItemEnd = 0xFFFEE00Du, kSequenceEnd = 0xFFFEE0DDu;
constexpr std::uint32_t kPixelData = 0x7FE00010u;
constexpr std::size_t kMaxMetaBytes = 1 << 16;

// Bytes read in order, with skipping; the offset counts the dataset's bytes (inflated ones
// for a deflated dataset).
class Source {
 public:
  virtual ~Source() = default;
  virtual bool read(std::uint8_t* out, std::size_t n) = 0;  // exactly n, or false
  virtual bool skip(std::uint64_t n) = 0;                   // false when fewer are left
  virtual bool atEnd() = 0;
  virtual std::uint64_t offset() const = 0;
};

class MemorySource final : public Source {
 public:
  explicit MemorySource(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool read(std::uint8_t* out, std::size_t n) override {
    if (n > bytes_.size() - pos_) return false;
    if (n == 0) return true;  // bytes_.data() may be null
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool skip(std::uint64_t n) override {
    if (n > bytes_.size() - pos_) return false;
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  bool atEnd() override { return pos_ == bytes_.size(); }
  std::uint64_t offset() const override { return pos_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

class FileSource final : public Source {
 public:
  explicit FileSource(const std::filesystem::path& file) : file_(std::fopen(file.c_str(), "rb"), &std::fclose) {
    struct stat st {};
    if (!file_ || ::fstat(::fileno(file_.get()), &st) != 0) throwIo(file.string(), "cannot open the received file");
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  bool read(std::uint8_t* out, std::size_t n) override {
    if (n > size_ - pos_ || std::fread(out, 1, n, file_.get()) != n) return false;
    pos_ += n;
    return true;
  }
  bool skip(std::uint64_t n) override {
    if (n > size_ - pos_) return false;
    if (::fseeko(file_.get(), static_cast<off_t>(pos_ + n), SEEK_SET) != 0) return false;
    pos_ += n;
    return true;
  }
  bool atEnd() override { return pos_ == size_; }
  std::uint64_t offset() const override { return pos_; }

 private:
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
  std::uint64_t size_ = 0, pos_ = 0;
};

// A raw deflate stream (Deflated Explicit VR Little Endian, as DCMTK reads it) over another source.
class InflateSource final : public Source {
 public:
  InflateSource(Source& compressed, std::uint64_t maxInflated, std::string where)
      : in_(compressed), maxInflated_(maxInflated), where_(std::move(where)) {
    if (inflateInit2(&z_, -MAX_WBITS) != Z_OK) throw Error(ErrorKind::Internal, "zlib", "inflateInit2 failed");
  }
  ~InflateSource() override { inflateEnd(&z_); }
  InflateSource(const InflateSource&) = delete;
  InflateSource& operator=(const InflateSource&) = delete;

  bool read(std::uint8_t* out, std::size_t n) override {
    while (n > 0) {
      if (!fill()) return false;
      const std::size_t take = std::min(n, have_ - used_);
      std::memcpy(out, out_.data() + used_, take);
      used_ += take, pos_ += take, out += take, n -= take;
    }
    return true;
  }
  bool skip(std::uint64_t n) override {
    while (n > 0) {
      if (!fill()) return false;
      const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(n, have_ - used_));
      used_ += take, pos_ += take, n -= take;
    }
    return true;
  }
  bool atEnd() override { return !fill(); }
  std::uint64_t offset() const override { return pos_; }

 private:
  // Inflated bytes available after it (false: the stream ended or is broken).
  bool fill() {
    while (used_ == have_) {
      if (ended_) return false;
      if (z_.avail_in == 0) {
        std::size_t got = 0;
        while (got < in_buf_.size() && in_.read(in_buf_.data() + got, 1)) ++got;  // the tail may be short
        if (got == 0) return false;
        z_.next_in = in_buf_.data();
        z_.avail_in = static_cast<uInt>(got);
      }
      z_.next_out = out_.data();
      z_.avail_out = static_cast<uInt>(out_.size());
      const int rc = inflate(&z_, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END) return false;
      ended_ = rc == Z_STREAM_END;
      have_ = out_.size() - z_.avail_out, used_ = 0;
      if (pos_ + have_ > maxInflated_)
        throwBadInput(where_, "dataset refused at compressed byte " + std::to_string(in_.offset()) +
                                  ": it inflates to more than max-inflated-size " + std::to_string(maxInflated_) +
                                  " bytes");
    }
    return true;
  }

  Source& in_;
  std::uint64_t maxInflated_;
  std::string where_;
  z_stream z_{};
  std::array<std::uint8_t, 4096> in_buf_{};
  std::array<std::uint8_t, 65536> out_{};
  std::size_t have_ = 0, used_ = 0;
  std::uint64_t pos_ = 0;
  bool ended_ = false;
};

struct Encoding {
  bool explicitVr = true;
  bool littleEndian = true;
};

enum class Kind { Elements, Items, Fragments };  // a dataset or item; a sequence; encapsulated pixel data

struct Frame {
  Kind kind;
  Encoding enc;
  std::uint64_t end;    // kOpen: closed by a delimiter (or, at the top, by the end of the data)
  std::uint64_t limit;  // the nearest defined end of this or an enclosing container
  // Private creators of this item, (group << 8 | block) → name, for the dictionary in implicit VR.
  std::vector<std::pair<std::uint32_t, std::string>> creators;
};

bool isLongVr(const char vr[2]) {
  static const char* const longs[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"};
  for (const char* v : longs)
    if (vr[0] == v[0] && vr[1] == v[1]) return true;
  return false;
}

bool isKnownVr(const char vr[2]) {
  static const char* const shorts[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO",
                                       "LT", "PN", "SH", "SL", "SS", "ST", "TM", "UI", "UL", "US"};
  if (isLongVr(vr)) return true;
  for (const char* v : shorts)
    if (vr[0] == v[0] && vr[1] == v[1]) return true;
  return false;
}

std::string hexTag(std::uint32_t tag) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "(%04X,%04X)", tag >> 16, tag & 0xFFFFu);
  return buf;
}

class Scanner {
 public:
  Scanner(Source& src, const DatasetLimits& limits, std::string where, std::uint64_t base)
      : src_(src), limits_(limits), where_(std::move(where)), base_(base) {}

  DatasetShape scan(Encoding enc) {
    frames_.push_back(Frame{Kind::Elements, enc, kOpen, kOpen, {}});
    for (;;) {
      Frame& f = frames_.back();
      const std::uint64_t pos = src_.offset();
      if (f.end != kOpen && pos == f.end) {
        pop();
        continue;
      }
      if (frames_.size() == 1 && src_.atEnd()) break;
      if (src_.atEnd()) fail(pos, 0, "truncated: a sequence or item is not closed");
      std::uint8_t raw[4];
      if (!src_.read(raw, 4)) fail(pos, 0, "truncated tag");
      const std::uint32_t tag = (std::uint32_t{u16(raw, f.enc)} << 16) | u16(raw + 2, f.enc);
      switch (f.kind) {
        case Kind::Elements: element(tag, pos); break;
        case Kind::Items: item(tag, pos); break;
        case Kind::Fragments: fragment(tag, pos); break;
      }
      if (src_.offset() > frames_.back().limit) fail(pos, tag, "runs past the end of its item or sequence");
    }
    return shape_;
  }

 private:
  std::uint16_t u16(const std::uint8_t* b, Encoding e) const {
    return static_cast<std::uint16_t>(e.littleEndian ? (b[0] | (b[1] << 8)) : ((b[0] << 8) | b[1]));
  }
  std::uint32_t readU32(Encoding e, std::uint64_t pos, std::uint32_t tag) {
    std::uint8_t b[4];
    if (!src_.read(b, 4)) fail(pos, tag, "truncated length");
    return e.littleEndian ? (std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 | std::uint32_t{b[3]} << 24)
                          : (std::uint32_t{b[3]} | std::uint32_t{b[2]} << 8 | std::uint32_t{b[1]} << 16 | std::uint32_t{b[0]} << 24);
  }

  [[noreturn]] void fail(std::uint64_t pos, std::uint32_t tag, const std::string& what) const {
    throwBadInput(where_, "dataset refused at byte " + std::to_string(base_ + pos) + (tag ? " " + hexTag(tag) : "") + ": " + what);
  }

  void count(std::uint64_t pos, std::uint32_t tag) {
    if (++shape_.elements > limits_.maxElements)
      fail(pos, tag, "more than " + std::to_string(limits_.maxElements) + " elements (max-dataset-elements)");
  }
  void value(std::uint64_t length, std::uint64_t pos, std::uint32_t tag) {
    if (length > limits_.maxValueLength)
      fail(pos, tag, "a value of " + std::to_string(length) + " bytes, over max-element-length " +
                         std::to_string(limits_.maxValueLength));
    shape_.longestValue = std::max(shape_.longestValue, length);
  }

  void push(Kind kind, Encoding enc, std::uint32_t length, std::uint64_t pos, std::uint32_t tag) {
    const std::uint64_t start = src_.offset();
    const std::uint64_t end = length == kUndefinedLength ? kOpen : start + length;
    const std::uint64_t parentLimit = frames_.back().limit;
    if (end != kOpen && end > parentLimit) fail(pos, tag, "length runs past the end of its item or sequence");
    if (kind == Kind::Items || kind == Kind::Fragments) {
      ++depth_;
      if (depth_ > limits_.maxDepth)
        fail(pos, tag, "sequences nested deeper than max-dataset-depth " + std::to_string(limits_.maxDepth));
      shape_.depth = std::max(shape_.depth, depth_);
    }
    frames_.push_back(Frame{kind, enc, end, std::min(end, parentLimit), {}});
  }
  void pop() {
    if (frames_.back().kind != Kind::Elements) --depth_;
    frames_.pop_back();
  }

  // In implicit VR, whether DCMTK's dictionary makes a defined-length element a sequence.
  bool dictionarySaysSequence(const Frame& f, std::uint32_t tag) const {
    const auto group = static_cast<Uint16>(tag >> 16), elem = static_cast<Uint16>(tag & 0xFFFFu);
    const char* creator = nullptr;
    if ((group & 1u) != 0 && elem >= 0x1000) {
      const std::uint32_t key = (std::uint32_t{group} << 8) | (elem >> 8);
      for (const auto& [k, name] : f.creators)
        if (k == key) creator = name.c_str();
    }
    return DcmTag(group, elem, creator).getEVR() == EVR_SQ;
  }

  void element(std::uint32_t tag, std::uint64_t pos) {
    Frame& f = frames_.back();
    if (tag == kItemEnd) {
      if (readU32(f.enc, pos, tag) != 0 || f.end != kOpen || frames_.size() == 1)
        fail(pos, tag, "an item delimiter where no item of undefined length is open");
      pop();
      return;
    }
    if ((tag >> 16) == 0xFFFE) fail(pos, tag, "an item or sequence delimiter among elements");
    // DCMTK reads group 0002 at the top as more meta header, in another encoding than ours.
    if ((tag >> 16) == 0x0002 && frames_.size() == 1) fail(pos, tag, "a meta header element in the dataset");
    count(pos, tag);
    char vr[2] = {0, 0};
    std::uint32_t length = 0;
    if (f.enc.explicitVr) {
      std::uint8_t b[2];
      if (!src_.read(b, 2)) fail(pos, tag, "truncated VR");
      vr[0] = static_cast<char>(b[0]), vr[1] = static_cast<char>(b[1]);
      if (!isKnownVr(vr)) fail(pos, tag, "unknown VR");
      if (isLongVr(vr)) {
        if (!src_.skip(2)) fail(pos, tag, "truncated length");
        length = readU32(f.enc, pos, tag);
      } else {
        if (!src_.read(b, 2)) fail(pos, tag, "truncated length");
        length = u16(b, f.enc);
      }
    } else {
      length = readU32(f.enc, pos, tag);
    }
    const bool sq = vr[0] == 'S' && vr[1] == 'Q', un = vr[0] == 'U' && vr[1] == 'N';
    if (length == kUndefinedLength) {
      if (tag == kPixelData && !sq && !un) {
        push(Kind::Fragments, f.enc, length, pos, tag);
      } else {
        // SQ, UN (an implicit little endian sequence, PS3.5 6.2.2) or anything DCMTK reads as one.
        push(Kind::Items, un ? Encoding{false, true} : f.enc, length, pos, tag);
      }
      return;
    }
    value(length, pos, tag);
    if (src_.offset() + length > f.limit) fail(pos, tag, "a value longer than its item or sequence");
    if (sq || (!f.enc.explicitVr && dictionarySaysSequence(f, tag))) {
      push(Kind::Items, f.enc, length, pos, tag);
      return;
    }
    const auto group = tag >> 16, elem = tag & 0xFFFFu;
    if ((group & 1u) != 0 && elem >= 0x10 && elem <= 0xFF && length <= 64) {
      std::string name(length, '\0');
      if (!src_.read(reinterpret_cast<std::uint8_t*>(name.data()), length)) fail(pos, tag, "truncated value");
      while (!name.empty() && (name.back() == ' ' || name.back() == '\0')) name.pop_back();
      f.creators.emplace_back((group << 8) | elem, std::move(name));
      return;
    }
    if (!src_.skip(length)) fail(pos, tag, "a value longer than the data left");
  }

  void item(std::uint32_t tag, std::uint64_t pos) {
    const Frame& f = frames_.back();
    const std::uint32_t length = readU32(f.enc, pos, tag);
    if (tag == kSequenceEnd) {
      if (length != 0 || f.end != kOpen) fail(pos, tag, "a sequence delimiter in a sequence of defined length");
      pop();
      return;
    }
    if (tag != kItem) fail(pos, tag, "not an item in a sequence");
    count(pos, tag);
    push(Kind::Elements, f.enc, length, pos, tag);
  }

  void fragment(std::uint32_t tag, std::uint64_t pos) {
    const Frame& f = frames_.back();
    const std::uint32_t length = readU32(f.enc, pos, tag);
    if (tag == kSequenceEnd) {
      if (length != 0) fail(pos, tag, "a sequence delimiter with a length");
      pop();
      return;
    }
    if (tag != kItem || length == kUndefinedLength) fail(pos, tag, "not a fragment of defined length in pixel data");
    count(pos, tag);
    value(length, pos, tag);
    if (src_.offset() + length > f.limit || !src_.skip(length)) fail(pos, tag, "a fragment longer than the data left");
  }

  Source& src_;
  const DatasetLimits& limits_;
  std::string where_;
  std::uint64_t base_;  // where the dataset starts in the file, for the messages
  std::vector<Frame> frames_;
  int depth_ = 0;
  DatasetShape shape_;
};


std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// The meta group (explicit VR little endian, its length first): returns the transfer syntax.
// Read strictly, so that DCMTK, which reads it leniently (on past a wrong group length,
// over unknown VRs, auto-detecting an unknown transfer syntax), finds the dataset where we
// do and in the encoding we scan: any doubt is a refusal.
std::string readMeta(Source& src, const std::string& where) {
  std::uint8_t head[12];
  if (!src.read(head, 12) || head[0] != 2 || head[1] != 0 || head[2] != 0 || head[3] != 0 || head[4] != 'U' ||
      head[5] != 'L' || head[6] != 4 || head[7] != 0)
    throwBadInput(where, "(0002,0000) FileMetaInformationGroupLength: missing in the meta header");
  const std::uint32_t groupLength = std::uint32_t{head[8]} | std::uint32_t{head[9]} << 8 | std::uint32_t{head[10]} << 16 |
                                    std::uint32_t{head[11]} << 24;
  if (groupLength > kMaxMetaBytes) throwBadInput(where, "meta header longer than " + std::to_string(kMaxMetaBytes) + " bytes");
  std::vector<std::uint8_t> meta(groupLength);
  if (!src.read(meta.data(), meta.size())) throwBadInput(where, "truncated meta header");
  std::size_t at = 0;
  std::string transferSyntax;
  while (at + 8 <= meta.size()) {
    const std::uint32_t tag = (std::uint32_t{meta[at]} | std::uint32_t{meta[at + 1]} << 8) << 16 |
                              (std::uint32_t{meta[at + 2]} | std::uint32_t{meta[at + 3]} << 8);
    const char vr[2] = {static_cast<char>(meta[at + 4]), static_cast<char>(meta[at + 5])};
    // Each with the VR of DCMTK's dictionary: given another (a TransferSyntaxUID as TM), DCMTK
    // does not take the element for what it is and guesses the dataset's encoding.
    const DcmVR known = DcmTag(static_cast<Uint16>(tag >> 16), static_cast<Uint16>(tag & 0xFFFFu)).getVR();
    if ((tag >> 16) != 0x0002 || !isKnownVr(vr) || known.getEVR() == EVR_UNKNOWN ||
        std::strncmp(known.getVRName(), vr, 2) != 0)
      throwBadInput(where, "meta header element " + hexTag(tag) + ": not a meta element of its dictionary VR");
    std::size_t length = 0, header = 8;
    if (isLongVr(vr)) {
      if (at + 12 > meta.size()) break;
      length = std::size_t{meta[at + 8]} | std::size_t{meta[at + 9]} << 8 | std::size_t{meta[at + 10]} << 16 |
               std::size_t{meta[at + 11]} << 24;
      header = 12;
    } else {
      length = std::size_t{meta[at + 6]} | std::size_t{meta[at + 7]} << 8;
    }
    if (length > meta.size() - at - header) throwBadInput(where, "meta header element " + hexTag(tag) + " runs past the group");
    if (tag == 0x00020010u) transferSyntax = trimmed(std::string(reinterpret_cast<const char*>(meta.data() + at + header), length));
    at += header + length;
  }
  if (at != meta.size()) throwBadInput(where, "meta header elements do not end at its group length");
  if (transferSyntax.empty()) throwBadInput(where, "(0002,0010) TransferSyntaxUID: missing in the meta header");
  if (DcmXfer(transferSyntax.c_str()).getXfer() == EXS_Unknown)
    throwBadInput(where, "(0002,0010) TransferSyntaxUID: '" + transferSyntax + "' is not a transfer syntax DCMTK knows");
  return transferSyntax;
}

DatasetShape scanSource(Source& src, std::span<const std::uint8_t> head, const DatasetLimits& limits,
                        const std::string& where) {
  const bool part10 = head.size() >= 132 && std::memcmp(head.data() + 128, "DICM", 4) == 0;
  if (!part10) {
    // A bare dataset: explicit VR when the bytes after the first tag are a VR (as DCMTK guesses).
    Encoding enc{false, true};
    if (head.size() >= 6) {
      const char vr[2] = {static_cast<char>(head[4]), static_cast<char>(head[5])};
      enc.explicitVr = isKnownVr(vr);
    }
    return Scanner(src, limits, where, 0).scan(enc);
  }
  if (!src.skip(132)) throwBadInput(where, "truncated preamble");
  const DcmXfer xfer(readMeta(src, where).c_str());
  const std::uint64_t base = src.offset();
  const Encoding enc{xfer.isExplicitVR() != OFFalse, xfer.getByteOrder() != EBO_BigEndian};
  if (xfer.getStreamCompression() != ESC_none) {
    InflateSource inflated(src, limits.maxInflatedBytes, where + " (deflated)");
    return Scanner(inflated, limits, where + " (deflated)", 0).scan(enc);
  }
  return Scanner(src, limits, where, base).scan(enc);
}

}  // namespace

DatasetShape checkDatasetBounds(const std::filesystem::path& file, const DatasetLimits& limits) {
  std::array<std::uint8_t, 132> head{};
  std::size_t got = 0;
  {
    FileSource probe(file);
    while (got < head.size() && probe.read(head.data() + got, 1)) ++got;
  }
  FileSource src(file);
  return scanSource(src, std::span<const std::uint8_t>(head.data(), got), limits, file.string());
}

DatasetShape checkDatasetBounds(std::span<const std::uint8_t> bytes, const DatasetLimits& limits, const char* where) {
  MemorySource src(bytes);
  return scanSource(src, bytes.first(std::min<std::size_t>(bytes.size(), 132)), limits, where);
}

std::size_t parserStackBytes(const DatasetLimits& limits) {
  // DCMTK 3.6.7's reader takes about 1.5 KiB of stack per sequence level (a sequence and an
  // item frame; measured: 1.45 MiB for 1,000 levels, 11.5 MiB for 8,000); 4 KiB per level
  // and 1 MiB for the rest of the parse leave more than twice that.
  constexpr std::size_t kBase = 1 << 20, kPerLevel = 4096;
  return kBase + static_cast<std::size_t>(limits.maxDepth) * kPerLevel;
}

}  // namespace divitor::ingest
