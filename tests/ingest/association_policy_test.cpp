#include "core/ingest/association_policy.h"

#include <gtest/gtest.h>

namespace divitor::ingest {

namespace {
config::ScpConfig scpWith(std::vector<config::AllowEntry> allow) {
  config::ScpConfig scp;
  scp.aet = "DIVITOR";
  scp.allow = std::move(allow);
  return scp;
}
}  // namespace

TEST(AssociationPolicy, AcceptsAnyCallerWithoutAllowList) {
  EXPECT_FALSE(checkAssociation(scpWith({}), {"DIVITOR", "ANYONE", "10.1.2.3"}));
  EXPECT_FALSE(checkAssociation(scpWith({}), {"DIVITOR         ", " ANYONE ", "10.1.2.3"}));  // DICOM padding
}

TEST(AssociationPolicy, RefusesWrongCalledAe) {
  const auto r = checkAssociation(scpWith({}), {"OTHER", "CT01", "127.0.0.1"});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->refusal, Refusal::CalledAeNotRecognized);
  EXPECT_NE(r->reason.find("OTHER"), std::string::npos);
  EXPECT_TRUE(checkAssociation(scpWith({}), {"divitor", "CT01", "127.0.0.1"}));  // AE titles are case-sensitive
}

TEST(AssociationPolicy, AllowListByCallingAe) {
  const config::ScpConfig scp = scpWith({{"CT01", ""}, {"CT02", ""}});
  EXPECT_FALSE(checkAssociation(scp, {"DIVITOR", "CT02", "10.0.0.9"}));
  const auto r = checkAssociation(scp, {"DIVITOR", "CT03", "10.0.0.9"});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->refusal, Refusal::CallingAeNotAllowed);
  EXPECT_NE(r->reason.find("CT03"), std::string::npos);
}

TEST(AssociationPolicy, AllowListByHostAndBoth) {
  const config::ScpConfig scp = scpWith({{"", "10.0.0.5"}, {"CT01", "10.0.0.6"}});
  EXPECT_FALSE(checkAssociation(scp, {"DIVITOR", "WHOEVER", "10.0.0.5"}));
  EXPECT_FALSE(checkAssociation(scp, {"DIVITOR", "CT01", "10.0.0.6"}));
  const auto wrongHost = checkAssociation(scp, {"DIVITOR", "CT01", "10.0.0.7"});
  ASSERT_TRUE(wrongHost);
  EXPECT_EQ(wrongHost->refusal, Refusal::HostNotAllowed);
  const auto unknown = checkAssociation(scp, {"DIVITOR", "CT09", "10.0.0.7"});
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->refusal, Refusal::CallingAeNotAllowed);
}

}  // namespace divitor::ingest
