#pragma once
// A tiny built-in 5×7 bitmap font for labels on snapshots (digits, capitals, a lowercase
// m for "mm", and common punctuation; other lowercase letters are drawn as capitals,
// unknown characters as '?').
#include <array>
#include <cstdint>
#include <string_view>

namespace divitor {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// Row bits of a glyph, top row first; bit 4 is the leftmost column.
std::array<uint8_t, kGlyphHeight> glyphRows(char c);

// Width in pixels of a text drawn at `scale` (one blank column between glyphs).
int textWidth(std::string_view text, int scale);

}  // namespace divitor
