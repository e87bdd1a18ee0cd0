#pragma once
// A tiny built-in 5×7 bitmap font for labels on snapshots: digits, capitals (lowercase
// letters are drawn as capitals), common punctuation, unknown characters as '?'; and a
// lowercase m for the unit "mm" under its own code.
#include <array>
#include <cstdint>
#include <string_view>

namespace divitor {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
constexpr char kSmallM = '\x01';  // the lowercase m of "mm"

// Row bits of a glyph, top row first; bit 4 is the leftmost column.
std::array<uint8_t, kGlyphHeight> glyphRows(char c);

// Width in pixels of a text drawn at `scale` (one blank column between glyphs).
int textWidth(std::string_view text, int scale);

}  // namespace divitor
