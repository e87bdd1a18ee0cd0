#pragma once
// Mutated DICOM sessions for the network fuzzer (ScpNetworkFuzz, bench/netfuzz): a valid
// transcript (an association with a C-ECHO, or with a C-STORE of a small CT dataset, then
// the release) gets one to four structure-aware mutations of its PDUs, PDVs, items and
// dataset, and is cut into TCP sends of random sizes. Everything comes from one seed, so a
// session that hurts the server is replayed from the seed printed with it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/scp/raw_peer.h"

namespace divitor::scp::testing {

// SplitMix64 (Steele, Lea, Flood 2014): small, seedable, and the same on every machine.
class SessionRandom {
 public:
  explicit SessionRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n); n > 0.
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  bool oneIn(std::size_t n) { return below(n) == 0; }

 private:
  std::uint64_t state_;
};

struct MutatedSession {
  std::string bytes;                // what the peer sends
  std::vector<std::size_t> chunks;  // sizes of its sends, summing to bytes.size()
  std::string mutations;            // what was done, e.g. "pdu-length(2), bitflip(1)"
};

// Association + C-ECHO + release.
inline std::vector<std::string> echoTranscript() {
  return {RawPeer::associateRequest("FUZZ", "DIVITOR"), RawPeer::pdv(0x03, RawPeer::cEchoCommand()),
          RawPeer::releaseRequest()};
}

// Association for `sopClass` in explicit VR little endian + C-STORE of `dataset` in PDVs of
// `fragment` bytes + release.
inline std::vector<std::string> storeTranscript(const std::string& sopClass, const std::string& sopInstance,
                                                const std::string& dataset, std::size_t fragment = 4000) {
  std::vector<std::string> pdus{RawPeer::associateRequest("FUZZ", "DIVITOR", sopClass, "1.2.840.10008.1.2.1"),
                                RawPeer::pdv(0x03, RawPeer::cStoreCommand(sopClass, sopInstance))};
  for (std::size_t at = 0; at < dataset.size(); at += fragment) {
    const bool last = at + fragment >= dataset.size();
    pdus.push_back(RawPeer::pdv(last ? 0x02 : 0x00, dataset.substr(at, fragment)));
  }
  pdus.push_back(RawPeer::releaseRequest());
  return pdus;
}

namespace detail {

inline void put32(std::string& s, std::size_t at, std::uint32_t v) {  // big endian, as PDU headers are
  for (int i = 0; i < 4; ++i) s[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (24 - 8 * i)) & 0xFF);
}
inline void put16(std::string& s, std::size_t at, std::uint16_t v) {
  s[at] = static_cast<char>(v >> 8);
  s[at + 1] = static_cast<char>(v & 0xFF);
}
inline void put32le(std::string& s, std::size_t at, std::uint32_t v) {  // dataset values: little endian
  for (int i = 0; i < 4; ++i) s[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xFF);
}

// Lengths that parsers get wrong: none, one, off by one from the truth, the sign bit, all ones.
inline std::uint32_t interestingLength(SessionRandom& r, std::uint32_t truth) {
  const std::array<std::uint32_t, 10> values{0, 1, 2, truth - 1, truth + 1, truth * 2, 0x7FFFFFFFu, 0x80000000u,
                                            0xFFFFFFFFu, 0xFFFFFFFEu};
  return r.oneIn(4) ? static_cast<std::uint32_t>(r.next()) : values[r.below(values.size())];
}

inline std::size_t pickPdu(SessionRandom& r, const std::vector<std::string>& pdus, char type = 0) {
  std::vector<std::size_t> of;
  for (std::size_t i = 0; i < pdus.size(); ++i)
    if (type == 0 || (!pdus[i].empty() && pdus[i][0] == type)) of.push_back(i);
  return of.empty() ? r.below(pdus.size()) : of[r.below(of.size())];
}

}  // namespace detail

// One to four mutations of the transcript, then random send sizes (a quarter of the
// sessions trickle in sends of 1-16 bytes).
inline MutatedSession mutateSession(std::vector<std::string> pdus, std::uint64_t seed) {
  using namespace detail;
  SessionRandom r(seed);
  MutatedSession out;
  const std::size_t count = 1 + r.below(4);
  for (std::size_t m = 0; m < count && !pdus.empty(); ++m) {
    const std::size_t which = r.below(13);
    std::size_t p = pickPdu(r, pdus);
    std::string& pdu = pdus[p];
    std::string name;
    switch (which) {
      case 0: {  // bit flips anywhere in one PDU
        name = "bitflip";
        for (std::size_t k = 1 + r.below(8); k > 0 && !pdu.empty(); --k)
          pdu[r.below(pdu.size())] ^= static_cast<char>(1u << r.below(8));
        break;
      }
      case 1: {  // the PDU's length field
        name = "pdu-length";
        if (pdu.size() >= 6) put32(pdu, 2, interestingLength(r, static_cast<std::uint32_t>(pdu.size() - 6)));
        break;
      }
      case 2: {  // an item length inside the A-ASSOCIATE-RQ (its variable items start at 74)
        name = "item-length";
        p = pickPdu(r, pdus, 0x01);
        std::string& rq = pdus[p];
        if (rq.size() > 76) put16(rq, 74 + r.below(rq.size() - 76), static_cast<std::uint16_t>(interestingLength(r, 64)));
        break;
      }
      case 3: {  // the PDV item length of a P-DATA-TF
        name = "pdv-length";
        p = pickPdu(r, pdus, 0x04);
        std::string& pd = pdus[p];
        if (pd.size() >= 12) put32(pd, 6, interestingLength(r, static_cast<std::uint32_t>(pd.size() - 10)));
        break;
      }
      case 4: {  // a length or tag inside the dataset or command (little endian values)
        name = "value-length";
        p = pickPdu(r, pdus, 0x04);
        std::string& pd = pdus[p];
        if (pd.size() > 16) put32le(pd, 12 + r.below(pd.size() - 16), interestingLength(r, 256));
        break;
      }
      case 5: {  // the PDU type
        name = "pdu-type";
        if (!pdu.empty()) pdu[0] = static_cast<char>(r.below(256));
        break;
      }
      case 6: {  // a PDU cut short, and nothing after it
        name = "truncate";
        pdu.resize(r.below(pdu.size() + 1));
        pdus.resize(p + 1);
        break;
      }
      case 7: {  // random bytes inserted
        name = "insert";
        std::string junk(1 + r.below(64), '\0');
        for (char& c : junk) c = static_cast<char>(r.below(256));
        pdu.insert(r.below(pdu.size() + 1), junk);
        break;
      }
      case 8: {  // a PDU sent twice
        name = "duplicate";
        pdus.insert(pdus.begin() + static_cast<std::ptrdiff_t>(p), pdus[p]);
        break;
      }
      case 9: {  // a PDU left out
        name = "drop";
        if (pdus.size() > 1) pdus.erase(pdus.begin() + static_cast<std::ptrdiff_t>(p));
        break;
      }
      case 10: {  // two PDUs in the other order
        name = "swap";
        std::swap(pdus[p], pdus[r.below(pdus.size())]);
        break;
      }
      case 11: {  // a PDU of any type with a random body
        name = "garbage-pdu";
        std::string body(r.below(2000), '\0');
        for (char& c : body) c = static_cast<char>(r.below(256));
        std::string junk = std::string{static_cast<char>(r.below(256)), '\0', 0, 0, 0, 0} + body;
        put32(junk, 2, static_cast<std::uint32_t>(body.size()));
        pdus.insert(pdus.begin() + static_cast<std::ptrdiff_t>(r.below(pdus.size() + 1)), junk);
        break;
      }
      default: {  // a PDV's presentation context id or its control header
        name = "pdv-header";
        p = pickPdu(r, pdus, 0x04);
        std::string& pd = pdus[p];
        if (pd.size() >= 12) pd[10 + r.below(2)] = static_cast<char>(r.below(256));
        break;
      }
    }
    out.mutations += (out.mutations.empty() ? "" : ", ") + name + "(" + std::to_string(p) + ")";
  }
  for (const std::string& pdu : pdus) out.bytes += pdu;
  const bool trickle = r.oneIn(4);
  for (std::size_t left = out.bytes.size(); left > 0;) {
    const std::size_t n = std::min(left, trickle ? 1 + r.below(16) : 1 + r.below(8192));
    out.chunks.push_back(n);
    left -= n;
  }
  return out;
}

}  // namespace divitor::scp::testing
