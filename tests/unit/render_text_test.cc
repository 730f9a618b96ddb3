// Text on frames: UTF-8 decoded strictly, drawn with a real font (FreeType, DejaVu Sans
// from fonts-dejavu-core), a character the font lacks named in a warning, never a silent
// '?'.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/render/font.h"
#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;

TEST(RenderText, Utf8IsDecodedAndInvalidBytesAreFlagged) {
  bool bad = true;
  EXPECT_EQ(decode_utf8("a\xC2\xB0\xC2\xB5\xE2\x82\xAC\xF0\x9F\x98\x80", &bad),
            (std::vector<char32_t>{U'a', 0xB0, 0xB5, 0x20AC, 0x1F600}));
  EXPECT_FALSE(bad);
  EXPECT_EQ(decode_utf8("x\xC3(", &bad), (std::vector<char32_t>{U'x', 0xFFFD, U'('}));
  EXPECT_TRUE(bad);
  decode_utf8("\xC0\xAF", &bad);  // overlong '/'
  EXPECT_TRUE(bad);
  decode_utf8("\xED\xA0\x80", &bad);  // a surrogate
  EXPECT_TRUE(bad);
  EXPECT_EQ(code_point_name(0x6F22), "U+6F22 '\xE6\xBC\xA2'");
}

std::vector<std::uint8_t> ink(Font& font, const std::string& text, std::vector<char32_t>* missing = nullptr) {
  std::vector<std::uint8_t> rgb(64 * 40 * 3, 0);
  const std::uint8_t white[3] = {255, 255, 255};
  auto m = font.draw(rgb, 64, 40, 4, 4, text, 24, white);
  if (missing) *missing = m;
  return rgb;
}

long lit(const std::vector<std::uint8_t>& rgb) {
  long n = 0;
  for (std::size_t i = 0; i < rgb.size(); i += 3) n += rgb[i] > 128;
  return n;
}

TEST(RenderText, NonAsciiCharactersGetTheirOwnGlyphs) {
  auto font = Font::load();
  EXPECT_NE(font->file().find("DejaVuSans"), std::string::npos) << font->file();
  const auto question = ink(*font, "?");
  for (const std::string s : {"\xC2\xB0", "\xC2\xB5", "\xC3\xA9", "\xCE\x94", "\xE2\x86\x92"}) {  // ° µ é Δ →
    std::vector<char32_t> missing;
    const auto g = ink(*font, s, &missing);
    EXPECT_TRUE(missing.empty()) << s;
    EXPECT_GT(lit(g), 10) << s;
    EXPECT_NE(g, question) << s << " drawn as '?'";
  }
  // A proportional font at the size asked: twice the pixel size, twice the width.
  const int w18 = font->text_width("Attitude error", 18);
  EXPECT_NEAR(font->text_width("Attitude error", 36), 2 * w18, 0.05 * w18);  // hinting rounds each advance
  EXPECT_GT(font->text_width("WWW", 20), font->text_width("iii", 20));
}

TEST(RenderText, AGlyphTheFontLacksIsNamedInTheFramesWarnings) {
  auto font = Font::load();
  const char32_t han = 0x6F22;  // CJK: not in DejaVu Sans
  ASSERT_FALSE(font->has_glyph(han));
  std::vector<char32_t> missing;
  ink(*font, "a\xE6\xBC\xA2", &missing);
  EXPECT_EQ(missing, std::vector<char32_t>{han});

  CameraSpec cam = plain_camera(160, 120, Vec3(-3, 0, 0), Vec3::Zero());
  cam.overlays.set("text", {"fuel \xE6\xBC\xA2 \xC2\xB0", {}});
  SceneSpec s;
  s.cameras.push_back(cam);
  const Frame f = render_frame(s, {}, {}, fresh_dir("glyph"));
  bool named = false;
  for (const auto& w : f.summary["warnings"]) {
    const std::string t = w.get<std::string>();
    named = named || (t.find("U+6F22") != std::string::npos && t.find("DejaVu Sans") != std::string::npos);
    EXPECT_EQ(t.find("U+00B0"), std::string::npos) << "the degree sign has a glyph: " << t;
  }
  EXPECT_TRUE(named) << f.summary["warnings"].dump();
}

}  // namespace
}  // namespace tvsim
