#include "core/dicom/associate_request.h"

#include <cstdint>
#include <utility>

namespace divitor::dicom {

namespace {

constexpr std::size_t kPduHeader = 6;      // type, reserved, 4-byte length
constexpr std::size_t kFixedFields = 68;   // protocol version, reserved, called AE, calling AE, 32 reserved
constexpr std::size_t kItemHeader = 4;     // type, reserved, 2-byte length
constexpr std::size_t kMaxUid = 64;

std::uint32_t be16(std::span<const unsigned char> b, std::size_t at) {
  return (std::uint32_t{b[at]} << 8) | b[at + 1];
}

std::string hex(unsigned type) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[(type >> 4) & 15] + digits[type & 15];
}

// An item or sub-item header at `at` of `b`, whose value must end by `end`.
struct Item {
  unsigned type = 0;
  std::size_t at = 0, value = 0, length = 0;  // header offset, value offset, value length
  std::size_t end() const { return value + length; }
};

// The item at `at`, or a problem when its header or value does not fit before `end`.
std::string readItem(std::span<const unsigned char> b, std::size_t at, std::size_t end, const char* within, Item& item) {
  if (end - at < kItemHeader)
    return std::string("a truncated item header in ") + within + " at byte " + std::to_string(at);
  item.type = b[at];
  item.at = at;
  item.value = at + kItemHeader;
  item.length = be16(b, at + 2);
  if (item.length > end - item.value)
    return "item " + hex(item.type) + " at byte " + std::to_string(at) + " is " + std::to_string(item.length) +
           " bytes long, past the end of " + within + " (" + std::to_string(end - item.value) + " bytes left)";
  return "";
}

std::string lengthProblem(const Item& item, const char* what, std::size_t min, std::size_t max) {
  if (item.length >= min && item.length <= max) return "";
  return std::string(what) + " (item " + hex(item.type) + ") at byte " + std::to_string(item.at) + " has length " +
         std::to_string(item.length) + ", not " + (min == max ? std::to_string(min) : std::to_string(min) + ".." + std::to_string(max));
}

// Abstract syntax (0x30) and transfer syntaxes (0x40) exactly filling the context after its
// 4 fixed bytes (context id, reserved, reserved, reserved).
std::string presentationContextProblem(std::span<const unsigned char> b, const Item& pc) {
  if (pc.length < 4) return lengthProblem(pc, "a presentation context", 4, 65535);
  int abstract = 0, transfer = 0;
  for (std::size_t at = pc.value + 4; at < pc.end();) {
    Item sub;
    if (std::string p = readItem(b, at, pc.end(), "a presentation context", sub); !p.empty()) return p;
    if (sub.type == 0x30) {
      ++abstract;
      if (std::string p = lengthProblem(sub, "an abstract syntax", 1, kMaxUid); !p.empty()) return p;
    } else if (sub.type == 0x40) {
      ++transfer;
      if (std::string p = lengthProblem(sub, "a transfer syntax", 1, kMaxUid); !p.empty()) return p;
    } else {
      return "a presentation context at byte " + std::to_string(pc.at) + " holds sub-item " + hex(sub.type) +
             " at byte " + std::to_string(sub.at) + " (only 0x30 and 0x40 belong there)";
    }
    at = sub.end();
  }
  if (abstract != 1 || transfer < 1)
    return "the presentation context at byte " + std::to_string(pc.at) + " has " + std::to_string(abstract) +
           " abstract syntax(es) and " + std::to_string(transfer) + " transfer syntax(es) (one and at least one)";
  return "";
}

// User information sub-items (Annex D.3.3) exactly filling the item; unknown ones are allowed
// when they fit (PS3.7 D.3.3: extended negotiation the SCP does not know is ignored).
std::string userInformationProblem(std::span<const unsigned char> b, const Item& ui) {
  int maximumLength = 0;
  for (std::size_t at = ui.value; at < ui.end();) {
    Item sub;
    if (std::string p = readItem(b, at, ui.end(), "the user information", sub); !p.empty()) return p;
    std::string p;
    switch (sub.type) {
      case 0x51:
        ++maximumLength;
        p = lengthProblem(sub, "the maximum length", 4, 4);
        break;
      case 0x52: p = lengthProblem(sub, "the implementation class UID", 1, kMaxUid); break;
      case 0x53: p = lengthProblem(sub, "the asynchronous operations window", 4, 4); break;
      case 0x55: p = lengthProblem(sub, "the implementation version name", 1, 16); break;
      case 0x54:  // SCP/SCU role selection: UID length, UID, SCU role, SCP role
        if (sub.length < 2 || be16(b, sub.value) == 0 || be16(b, sub.value) > kMaxUid ||
            sub.length != 2 + be16(b, sub.value) + 2)
          p = "an SCP/SCU role selection (item 0x54) at byte " + std::to_string(sub.at) +
              " whose UID length does not match its length " + std::to_string(sub.length);
        break;
      case 0x56:  // SOP class extended negotiation: UID length, UID, application information
        if (sub.length < 2 || be16(b, sub.value) == 0 || be16(b, sub.value) > kMaxUid || 2u + be16(b, sub.value) > sub.length)
          p = "an extended negotiation (item 0x56) at byte " + std::to_string(sub.at) +
              " whose UID length does not fit its length " + std::to_string(sub.length);
        break;
      default: break;
    }
    if (!p.empty()) return p;
    at = sub.end();
  }
  if (maximumLength != 1)  // PS3.8 D.1: the maximum length sub-item shall be present, once
    return "the user information at byte " + std::to_string(ui.at) + " has " + std::to_string(maximumLength) +
           " maximum length sub-items (one)";
  return "";
}

}  // namespace

std::string associateRequestProblem(std::span<const unsigned char> pdu) {
  if (pdu.size() < kPduHeader + kFixedFields)
    return "an A-ASSOCIATE-RQ of " + std::to_string(pdu.size()) + " bytes (at least " +
           std::to_string(kPduHeader + kFixedFields) + ")";
  if (pdu[0] != 0x01) return "PDU type " + hex(pdu[0]) + ", not an A-ASSOCIATE-RQ (0x01)";
  const std::uint64_t length = (std::uint64_t{pdu[2]} << 24) | (std::uint64_t{pdu[3]} << 16) |
                               (std::uint64_t{pdu[4]} << 8) | std::uint64_t{pdu[5]};
  if (length != pdu.size() - kPduHeader)
    return "the PDU length says " + std::to_string(length) + " bytes, " + std::to_string(pdu.size() - kPduHeader) +
           " follow the header";
  // The AE titles (16 bytes each after the protocol version and a reserved field): ISO 646
  // without control characters or backslash, not all spaces (PS3.8 9.3.2, table 9-11). DCMTK
  // reads a title holding a NUL as the characters before it (as '' for a leading NUL),
  // accepts the association and then leaks what it built failing to acknowledge it.
  for (const auto& [offset, name] : {std::pair<std::size_t, const char*>{10, "called"}, {26, "calling"}}) {
    bool blank = true;
    for (std::size_t i = offset; i < offset + 16; ++i) {
      if (pdu[i] < 0x20 || pdu[i] > 0x7E || pdu[i] == '\\')
        return std::string("the ") + name + " AE title holds byte " + hex(pdu[i]) + " at byte " + std::to_string(i);
      if (pdu[i] != ' ') blank = false;
    }
    if (blank) return std::string("the ") + name + " AE title is all spaces (at byte " + std::to_string(offset) + ")";
  }
  int application = 0, contexts = 0, user = 0;
  for (std::size_t at = kPduHeader + kFixedFields; at < pdu.size();) {
    Item item;
    if (std::string p = readItem(pdu, at, pdu.size(), "the A-ASSOCIATE-RQ", item); !p.empty()) return p;
    std::string p;
    switch (item.type) {
      case 0x10:
        ++application;
        p = lengthProblem(item, "the application context", 1, kMaxUid);
        break;
      case 0x20:
        ++contexts;
        p = presentationContextProblem(pdu, item);
        break;
      case 0x50:
        ++user;
        p = userInformationProblem(pdu, item);
        break;
      default:
        p = "item " + hex(item.type) + " at byte " + std::to_string(item.at) +
            " (an A-ASSOCIATE-RQ holds items 0x10, 0x20 and 0x50)";
    }
    if (!p.empty()) return p;
    at = item.end();
  }
  if (application != 1 || contexts < 1 || user != 1)  // PS3.8 9.3.2, table 9-11
    return "an A-ASSOCIATE-RQ with " + std::to_string(application) + " application context(s), " +
           std::to_string(contexts) + " presentation context(s) and " + std::to_string(user) +
           " user information item(s) (one, at least one, one)";
  return "";
}

}  // namespace divitor::dicom
