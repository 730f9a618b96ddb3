// PNG files: round trip through libpng, files replaced whole, the writer queue.
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "engine/render/png_io.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

PngImage random_image(int w, int h, int channels, int depth, unsigned seed) {
  PngImage img{w, h, channels, depth, {}};
  img.data.resize(std::size_t(w) * std::size_t(h) * std::size_t(channels) * std::size_t(depth / 8));
  std::mt19937 rng(seed);
  for (auto& b : img.data) b = std::uint8_t(rng());
  return img;
}

TEST(RenderPng, RgbAndSixteenBitGreyRoundTripExactly) {
  const std::string dir = ::testing::TempDir();
  for (auto [channels, depth] : {std::pair{3, 8}, std::pair{1, 16}, std::pair{4, 8}}) {
    const PngImage img = random_image(37, 23, channels, depth, unsigned(channels * 100 + depth));
    const std::string path = dir + "/tvsim_png_rt_" + std::to_string(channels) + "_" + std::to_string(depth) + ".png";
    write_png(path, img);
    const PngImage back = read_png(path);
    EXPECT_EQ(back.width, 37);
    EXPECT_EQ(back.height, 23);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.bit_depth, depth);
    EXPECT_EQ(back.data, img.data);
    EXPECT_FALSE(fs::exists(path + ".tmp"));
  }
}

TEST(RenderPng, ExistingFileIsReplacedWholeAndBadInputIsAnError) {
  const std::string path = ::testing::TempDir() + "/tvsim_png_replace.png";
  { std::ofstream(path) << "old contents that are not a png"; }
  EXPECT_THROW(read_png(path), std::runtime_error);
  const PngImage img = random_image(8, 8, 3, 8, 1);
  write_png(path, img);
  EXPECT_EQ(read_png(path).data, img.data);
  PngImage wrong = img;
  wrong.data.pop_back();
  EXPECT_THROW(write_png(path, wrong), std::runtime_error);
  EXPECT_EQ(read_png(path).data, img.data);  // a failed write leaves the old file
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", img), std::runtime_error);
}

TEST(RenderPng, WriterQueueWritesEveryImageInOrderAndReportsErrors) {
  const std::string dir = ::testing::TempDir() + "/tvsim_png_queue";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<PngImage> imgs;
  {
    PngWriterQueue q(2);
    for (int i = 0; i < 10; ++i) {
      imgs.push_back(random_image(16, 9, 3, 8, unsigned(i)));
      q.submit(dir + "/" + std::to_string(i) + ".png", imgs.back());
    }
    q.submit("/nonexistent-dir/y.png", imgs[0]);
    q.wait_idle();
    EXPECT_EQ(q.written(), 10u);
    EXPECT_EQ(q.take_errors().size(), 1u);
  }
  for (int i = 0; i < 10; ++i) EXPECT_EQ(read_png(dir + "/" + std::to_string(i) + ".png").data, imgs[std::size_t(i)].data);
}

}  // namespace
}  // namespace tvsim
