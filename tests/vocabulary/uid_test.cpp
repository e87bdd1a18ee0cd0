#include "core/vocabulary/uid.h"

#include <gtest/gtest.h>

#include <string>

namespace divitor::vocabulary {

TEST(Uid, AcceptsDigitsAndDots) {
  EXPECT_TRUE(isValidUid("1"));
  EXPECT_TRUE(isValidUid("1.2.840.10008.5.1.4.1.1.2"));
  EXPECT_TRUE(isValidUid("1.02.3"));  // leading zero inside a component: tolerated
  EXPECT_TRUE(isValidUid(std::string(32, '1') + "." + std::string(31, '2')));  // exactly 64
}

TEST(Uid, RefusesAnythingThatCouldBecomeAHostilePath) {
  for (const std::string bad : {"", ".", "..", "../1.2", "1.2/3", "1..2", ".1.2", "1.2.", "1.2 ", " 1.2", "1.2\n",
                                "1.2a", "1.2\\3", "1.2.3/../../etc", "1,2"}) {
    EXPECT_FALSE(isValidUid(bad)) << "'" << bad << "'";
  }
  EXPECT_FALSE(isValidUid(std::string(65, '1')));
  EXPECT_FALSE(isValidUid(std::string("1.2\0.3", 6)));
}

}  // namespace divitor::vocabulary
