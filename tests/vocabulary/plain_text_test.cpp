#include "core/vocabulary/plain_text.h"

#include <gtest/gtest.h>

#include <string>

namespace divitor::vocabulary {

TEST(PlainText, PrintableTextUpToItsLimitIsPlainAndEmptyIsTheCallersRule) {
  EXPECT_TRUE(isPlainText("Clinique d'Orthodontie (Lyon) 3", 128));
  EXPECT_TRUE(isPlainText("Zahn\xc3\xa4rztin M\xc3\xbcller", 128)) << "UTF-8 bytes are not controls";
  EXPECT_TRUE(isPlainText(std::string(128, 'a'), 128));
  EXPECT_FALSE(isPlainText(std::string(129, 'a'), 128));
  EXPECT_TRUE(isPlainText("", 128));
}

TEST(PlainText, EveryControlCharacterIsRefused) {
  for (int c = 0; c < 0x20; ++c) EXPECT_FALSE(isPlainText(std::string("a") + static_cast<char>(c) + "b", 128)) << c;
  EXPECT_FALSE(isPlainText("a\x7f" "b", 128)) << "DEL";
  EXPECT_FALSE(isPlainText(std::string("a\0b", 3), 128));
}

}  // namespace divitor::vocabulary
