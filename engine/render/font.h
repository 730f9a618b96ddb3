// Text on frames (simulated time, labels, readouts): any UTF-8 string drawn with a real
// font through FreeType, anti-aliased, over a dark shadow so it reads on any background.
// The font is found through fontconfig ("DejaVu Sans" by default: Debian's
// fonts-dejavu-core). A character the font has no glyph for is drawn as the font's
// missing-glyph box and reported by name (U+XXXX), never replaced silently.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace tvsim {

// Code points of a UTF-8 string; an invalid byte sequence gives U+FFFD and sets *invalid.
std::vector<char32_t> decode_utf8(const std::string& text, bool* invalid = nullptr);

// "U+00B0 '°'" for messages.
std::string code_point_name(char32_t c);

class Font {
 public:
  // The font fontconfig matches for `family` (a file must exist and load); throws
  // std::runtime_error naming the family and what to install when there is none.
  static std::unique_ptr<Font> load(const std::string& family = "DejaVu Sans");
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const std::string& file() const { return file_; }
  const std::string& family() const { return family_; }

  // Draws `text` into an RGB image (rows top first), the top of its line box at y, its
  // left edge at x, with a pixel height of `px` (the line box; the em is ~0.8 px).
  // Clipped at the image border. Returns the code points the font has no glyph for
  // (each once), and sets *invalid when the string is not valid UTF-8.
  std::vector<char32_t> draw(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y,
                             const std::string& text, int px, const std::uint8_t color[3], bool* invalid = nullptr);

  int text_width(const std::string& text, int px);  // [px] advance of the whole string
  bool has_glyph(char32_t c) const;

 private:
  Font() = default;
  struct Glyph {
    int left = 0, top = 0, w = 0, h = 0, advance = 0;  // [px]; advance rounded from 26.6
    unsigned index = 0;
    std::vector<std::uint8_t> alpha;                   // w x h coverage
  };
  const Glyph& glyph(char32_t c, int px);
  void set_size(int px);

  struct Ft;
  std::unique_ptr<Ft> ft_;
  std::string file_, family_;
  int size_ = 0;
  std::map<std::pair<int, char32_t>, Glyph> cache_;
};

}  // namespace tvsim
