#include "core/ingest/fault_injection.h"

#include <gtest/gtest.h>

#include "core/error/error.h"

namespace divitor::ingest {

TEST(FaultInjection, EmptySpecInjectsNothing) {
  const FaultPlan plan = FaultPlan::parse("");
  EXPECT_FALSE(plan.any());
  FaultInjector injector(plan);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(injector.nextStoreFails());
}

TEST(FaultInjection, FailsAfterNForever) {
  FaultInjector injector(FaultPlan::parse("write-fail-after:2"));
  EXPECT_FALSE(injector.nextStoreFails());
  EXPECT_FALSE(injector.nextStoreFails());
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(injector.nextStoreFails());
}

TEST(FaultInjection, FailsForACountThenRecovers) {
  FaultInjector injector(FaultPlan::parse("write-fail-after:1,write-fail-count:2,store-delay-ms:0"));
  EXPECT_FALSE(injector.nextStoreFails());
  EXPECT_TRUE(injector.nextStoreFails());
  EXPECT_TRUE(injector.nextStoreFails());
  EXPECT_FALSE(injector.nextStoreFails());
}

TEST(FaultInjection, ParsesDelay) {
  EXPECT_EQ(FaultPlan::parse("store-delay-ms:250").storeDelay.count(), 250);
  EXPECT_TRUE(FaultPlan::parse("store-delay-ms:250").any());
  EXPECT_EQ(FaultPlan::parse("sync-delay-ms:40").syncDelay.count(), 40);
  EXPECT_TRUE(FaultPlan::parse("sync-delay-ms:40").any());
  EXPECT_FALSE(FaultPlan::parse("sync-delay-ms:0").any());
}

TEST(FaultInjection, MalformedSpecsAreErrorsNamingTheVariable) {
  for (const char* bad : {"write-fail-after", "write-fail-after:", "write-fail-after:-1", "write-fail-after:x",
                          "write-fail-after:1x", "explode:1", "write-fail-after:1,,", "sync-delay-ms:-5"}) {
    try {
      FaultPlan::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << bad;
      EXPECT_NE(std::string(e.what()).find("DIVITOR_FAULT"), std::string::npos) << e.what();
    }
  }
}

}  // namespace divitor::ingest
