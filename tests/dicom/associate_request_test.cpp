#include "core/dicom/associate_request.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace divitor::dicom {
namespace {

using Bytes = std::vector<unsigned char>;

void put16(Bytes& b, std::size_t v) {
  b.push_back(static_cast<unsigned char>(v >> 8));
  b.push_back(static_cast<unsigned char>(v));
}
Bytes item(unsigned type, const Bytes& value) {
  Bytes b{static_cast<unsigned char>(type), 0};
  put16(b, value.size());
  b.insert(b.end(), value.begin(), value.end());
  return b;
}
Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
Bytes context(unsigned id, const std::string& abstract, std::initializer_list<std::string> transfers) {
  Bytes v{static_cast<unsigned char>(id), 0, 0, 0};
  v = cat({v, item(0x30, text(abstract))});
  for (const std::string& t : transfers) v = cat({v, item(0x40, text(t))});
  return item(0x20, v);
}
Bytes aeTitle(const std::string& ae) {
  Bytes b = text(ae);
  b.resize(16, ' ');
  return b;
}
// The PDU around `items`: header, protocol version 1, called and calling AE, 32 reserved.
Bytes pdu(const Bytes& items) {
  Bytes body{0, 1, 0, 0};
  body = cat({body, aeTitle("DIVITOR"), aeTitle("STORESCU"), Bytes(32, 0), items});
  Bytes b{0x01, 0};
  const std::uint32_t n = static_cast<std::uint32_t>(body.size());
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(n >> s));
  return cat({b, body});
}
Bytes userInformation(const Bytes& extra = {}) {
  return item(0x50, cat({item(0x51, {0, 0, 0x40, 0}), item(0x52, text("1.2.276.0.7230010.3.0.3.6.7")), extra,
                         item(0x55, text("OFFIS_DCMTK_367"))}));
}
// What storescu sends for one CT slice (two transfer syntaxes).
Bytes storeRequest(const Bytes& extraUserItems = {}) {
  return pdu(cat({item(0x10, text("1.2.840.10008.3.1.1.1")),
                  context(1, "1.2.840.10008.5.1.4.1.1.2", {"1.2.840.10008.1.2.1", "1.2.840.10008.1.2"}),
                  userInformation(extraUserItems)}));
}

TEST(AssociateRequest, AWellFramedRequestHasNoProblem) {
  EXPECT_EQ(associateRequestProblem(storeRequest()), "");
  // Role selection (0x54), extended negotiation (0x56) and an item the SCP does not know (0x58).
  Bytes role{0, 25};
  role = cat({role, text("1.2.840.10008.5.1.4.1.1.2"), Bytes{1, 0}});
  Bytes extended{0, 25};
  extended = cat({extended, text("1.2.840.10008.5.1.4.1.1.2"), Bytes{1, 1, 1}});
  EXPECT_EQ(associateRequestProblem(storeRequest(cat({item(0x54, role), item(0x56, extended), item(0x58, {1, 0, 0, 0})}))), "");
}

TEST(AssociateRequest, EveryBrokenFrameIsNamedWithItsOffset) {
  const Bytes good = storeRequest();
  Bytes shortPdu = good;
  shortPdu.pop_back();  // one byte fewer than the header says
  EXPECT_NE(associateRequestProblem(shortPdu).find("PDU length says"), std::string::npos) << associateRequestProblem(shortPdu);

  // The application context's length overruns the PDU.
  Bytes overrun = good;
  overrun[74 + 2] = 0x7f;
  const std::string p = associateRequestProblem(overrun);
  EXPECT_NE(p.find("item 0x10 at byte 74"), std::string::npos) << p;
  EXPECT_NE(p.find("past the end"), std::string::npos) << p;

  auto problemOf = [](const Bytes& items) { return associateRequestProblem(pdu(items)); };
  const Bytes app = item(0x10, text("1.2.840.10008.3.1.1.1"));
  const Bytes ct = context(1, "1.2.840.10008.5.1.4.1.1.2", {"1.2.840.10008.1.2"});
  EXPECT_NE(problemOf(cat({app, context(1, std::string(65, '1'), {"1.2.840.10008.1.2"}), userInformation()})).find("abstract syntax"),
            std::string::npos);
  EXPECT_NE(problemOf(cat({app, context(1, "1.2", {std::string(65, '1')}), userInformation()})).find("transfer syntax"),
            std::string::npos);
  EXPECT_NE(problemOf(cat({app, context(1, "1.2", {}), userInformation()})).find("0 transfer syntax"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, item(0x20, {1, 0, 0, 0, 0x30, 0}), userInformation()})).find("truncated item header"),
            std::string::npos);
  EXPECT_NE(problemOf(cat({app, item(0x20, cat({Bytes{1, 0, 0, 0}, item(0x51, {0, 0, 0, 0})})), userInformation()}))
                .find("sub-item 0x51"),
            std::string::npos);
  EXPECT_NE(problemOf(cat({ct, userInformation()})).find("0 application context"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, userInformation()})).find("0 presentation context"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct, userInformation(), userInformation()})).find("2 user information"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct, item(0x21, {})})).find("item 0x21"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct})).find("0 user information"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct, item(0x50, item(0x51, {0, 0, 0x40}))})).find("maximum length"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct, item(0x50, item(0x52, text("1.2.3")))})).find("0 maximum length"), std::string::npos);
  EXPECT_NE(problemOf(cat({app, ct, item(0x50, item(0x55, text(std::string(17, 'V'))))})).find("version name"),
            std::string::npos);
  Bytes role{0, 30};  // says 30 UID bytes, holds 25
  role = cat({role, text("1.2.840.10008.5.1.4.1.1.2"), Bytes{1, 0}});
  EXPECT_NE(problemOf(cat({app, ct, item(0x50, cat({item(0x51, {0, 0, 0x40, 0}), item(0x54, role)}))})).find("role selection"),
            std::string::npos);
  Bytes fixedOnly(68);
  EXPECT_NE(associateRequestProblem(Bytes{0x01, 0, 0, 0, 0, 10}).find("at least"), std::string::npos);
  EXPECT_NE(associateRequestProblem(cat({Bytes{0x02, 0, 0, 0, 0, 68}, fixedOnly})).find("PDU type 0x02"), std::string::npos);
}

// Every prefix of a good request's body, framed as a whole PDU, is refused or (when the cut
// falls between items) well framed; none is read past its end (ASan watches).
TEST(AssociateRequest, EveryCutOfARequestIsRefusedWithoutReadingPastIt) {
  const Bytes good = storeRequest();
  int refused = 0;
  for (std::size_t n = 74; n < good.size(); ++n) {
    Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    const std::uint32_t body = static_cast<std::uint32_t>(n - 6);
    for (int i = 0; i < 4; ++i) cut[2 + i] = static_cast<unsigned char>(body >> (24 - 8 * i));
    if (!associateRequestProblem(cut).empty()) ++refused;
  }
  EXPECT_EQ(refused, static_cast<int>(good.size() - 74)) << "a cut request lacks at least its user information";
}

}  // namespace
}  // namespace divitor::dicom
