#include "engine/render/font.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

namespace tvsim {

std::vector<char32_t> decode_utf8(const std::string& s, bool* invalid) {
  std::vector<char32_t> out;
  if (invalid) *invalid = false;
  auto bad = [&] {
    out.push_back(0xFFFD);
    if (invalid) *invalid = true;
  };
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    int len = 0;
    char32_t cp = 0;
    if (c < 0x80) { out.push_back(c); ++i; continue; }
    if ((c & 0xE0) == 0xC0) { len = 2; cp = c & 0x1F; }
    else if ((c & 0xF0) == 0xE0) { len = 3; cp = c & 0x0F; }
    else if ((c & 0xF8) == 0xF0) { len = 4; cp = c & 0x07; }
    else { bad(); ++i; continue; }
    if (i + std::size_t(len) > n) { bad(); ++i; continue; }
    bool ok = true;
    for (int k = 1; k < len; ++k) {
      if ((p[i + std::size_t(k)] & 0xC0) != 0x80) { ok = false; break; }
      cp = (cp << 6) | (p[i + std::size_t(k)] & 0x3F);
    }
    // Overlong forms, surrogates and values past U+10FFFF are not UTF-8.
    const char32_t min[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (!ok || cp < min[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) { bad(); ++i; continue; }
    out.push_back(cp);
    i += std::size_t(len);
  }
  return out;
}

std::string code_point_name(char32_t c) {
  std::string utf8;
  if (c < 0x80) utf8 = std::string(1, char(c));
  else if (c < 0x800) utf8 = {char(0xC0 | (c >> 6)), char(0x80 | (c & 0x3F))};
  else if (c < 0x10000) utf8 = {char(0xE0 | (c >> 12)), char(0x80 | ((c >> 6) & 0x3F)), char(0x80 | (c & 0x3F))};
  else utf8 = {char(0xF0 | (c >> 18)), char(0x80 | ((c >> 12) & 0x3F)), char(0x80 | ((c >> 6) & 0x3F)), char(0x80 | (c & 0x3F))};
  if (c < 0x20 || c == 0x7F) return fmt::format("U+{:04X}", std::uint32_t(c));
  return fmt::format("U+{:04X} '{}'", std::uint32_t(c), utf8);
}

struct Font::Ft {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~Ft() {
    if (face) FT_Done_Face(face);
    if (lib) FT_Done_FreeType(lib);
  }
};

Font::~Font() = default;

std::unique_ptr<Font> Font::load(const std::string& family) {
  std::string file;
  {
    // fontconfig's own configuration, not the process-wide one FcInit keeps for ever.
    FcConfig* cfg = FcInitLoadConfigAndFonts();
    if (!cfg) throw std::runtime_error("fontconfig: cannot load its configuration");
    FcPattern* pat = FcNameParse(reinterpret_cast<const FcChar8*>(family.c_str()));
    FcConfigSubstitute(cfg, pat, FcMatchPattern);
    FcDefaultSubstitute(pat);
    FcResult res = FcResultNoMatch;
    FcPattern* m = FcFontMatch(cfg, pat, &res);
    FcChar8* f = nullptr;
    FcChar8* fam = nullptr;
    if (m && FcPatternGetString(m, FC_FILE, 0, &f) == FcResultMatch && f) {
      file = reinterpret_cast<const char*>(f);
      // fontconfig matches something whatever the family; insist on the family asked for.
      if (FcPatternGetString(m, FC_FAMILY, 0, &fam) != FcResultMatch || !fam ||
          FcStrCmpIgnoreCase(fam, reinterpret_cast<const FcChar8*>(family.c_str())) != 0)
        file.clear();
    }
    if (m) FcPatternDestroy(m);
    FcPatternDestroy(pat);
    FcConfigDestroy(cfg);
  }
  if (file.empty() || !std::filesystem::exists(file))
    throw std::runtime_error("no font '" + family + "' for text on frames (install the Debian package fonts-dejavu-core)");
  std::unique_ptr<Font> font(new Font());
  font->ft_ = std::make_unique<Ft>();
  if (FT_Init_FreeType(&font->ft_->lib) != 0) throw std::runtime_error("FreeType: cannot initialise");
  if (FT_New_Face(font->ft_->lib, file.c_str(), 0, &font->ft_->face) != 0)
    throw std::runtime_error("FreeType: cannot load the font file '" + file + "'");
  FT_Select_Charmap(font->ft_->face, FT_ENCODING_UNICODE);
  font->file_ = file;
  font->family_ = family;
  return font;
}

bool Font::has_glyph(char32_t c) const { return FT_Get_Char_Index(ft_->face, FT_ULong(c)) != 0; }

void Font::set_size(int px) {
  if (px == size_) return;
  // The line box is px high: ascender + descender of the em at 0.8 px.
  FT_Set_Pixel_Sizes(ft_->face, 0, FT_UInt(std::max(1, int(std::lround(0.8 * px)))));
  size_ = px;
}

const Font::Glyph& Font::glyph(char32_t c, int px) {
  const auto key = std::make_pair(px, c);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  set_size(px);
  Glyph g;
  g.index = FT_Get_Char_Index(ft_->face, FT_ULong(c));
  if (FT_Load_Glyph(ft_->face, g.index, FT_LOAD_DEFAULT) == 0 &&
      FT_Render_Glyph(ft_->face->glyph, FT_RENDER_MODE_NORMAL) == 0) {
    const FT_GlyphSlot s = ft_->face->glyph;
    g.left = s->bitmap_left;
    g.top = s->bitmap_top;
    g.w = int(s->bitmap.width);
    g.h = int(s->bitmap.rows);
    g.advance = int((s->advance.x + 32) >> 6);
    g.alpha.resize(std::size_t(g.w) * std::size_t(g.h));
    for (int r = 0; r < g.h; ++r)
      std::copy_n(s->bitmap.buffer + std::ptrdiff_t(r) * s->bitmap.pitch, g.w, g.alpha.begin() + std::ptrdiff_t(r) * g.w);
  }
  return cache_.emplace(key, std::move(g)).first->second;
}

int Font::text_width(const std::string& text, int px) {
  int w = 0;
  for (char32_t c : decode_utf8(text)) w += glyph(c, px).advance;
  return w;
}

std::vector<char32_t> Font::draw(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y,
                                 const std::string& text, int px, const std::uint8_t color[3], bool* invalid) {
  std::vector<char32_t> missing;
  const std::vector<char32_t> cps = decode_utf8(text, invalid);
  set_size(px);
  const int ascender = int((ft_->face->size->metrics.ascender + 32) >> 6);
  const int baseline = y + std::max(ascender, int(std::lround(0.75 * px)));
  const int shadow = std::max(1, px / 14);
  auto blend = [&](int X, int Y, int a, const std::uint8_t c[3]) {
    if (X < 0 || Y < 0 || X >= width || Y >= height || a <= 0) return;
    std::uint8_t* p = rgb.data() + (std::size_t(Y) * std::size_t(width) + std::size_t(X)) * 3;
    for (int k = 0; k < 3; ++k) p[k] = std::uint8_t((p[k] * (255 - a) + c[k] * a + 127) / 255);
  };
  static const std::uint8_t dark[3] = {0, 0, 0};
  for (int pass = 0; pass < 2; ++pass) {  // shadow, then ink
    int pen = x;
    unsigned prev = 0;
    for (char32_t c : cps) {
      const Glyph& g = glyph(c, px);
      if (pass == 0 && g.index == 0 && c != ' ' && std::find(missing.begin(), missing.end(), c) == missing.end())
        missing.push_back(c);
      if (prev && g.index && FT_HAS_KERNING(ft_->face)) {
        FT_Vector k{};
        if (FT_Get_Kerning(ft_->face, prev, g.index, FT_KERNING_DEFAULT, &k) == 0) pen += int((k.x + 32) >> 6);
      }
      const int ox = pen + g.left + (pass == 0 ? shadow : 0), oy = baseline - g.top + (pass == 0 ? shadow : 0);
      for (int r = 0; r < g.h; ++r)
        for (int q = 0; q < g.w; ++q) {
          const int a = g.alpha[std::size_t(r) * std::size_t(g.w) + std::size_t(q)];
          blend(ox + q, oy + r, pass == 0 ? a * 3 / 4 : a, pass == 0 ? dark : color);
        }
      pen += g.advance;
      prev = g.index;
    }
  }
  return missing;
}

}  // namespace tvsim
