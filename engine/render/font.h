// A tiny built-in 5x7 bitmap font for text on frames (simulated time, labels): digits,
// upper and lower case letters and a few symbols. No font files needed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tvsim {

// Draws `text` into an RGB image (rows top first) with its top-left corner at (x, y), each
// font pixel as a scale x scale block, over a dark shadow one block down-right so it reads
// on any background. Clipped at the image border.
void draw_text(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
               int scale, const std::uint8_t color[3]);

int text_width(const std::string& text, int scale);  // [px]
constexpr int kGlyphHeight = 7;

}  // namespace tvsim
