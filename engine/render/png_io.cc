#include "engine/render/png_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include <png.h>

namespace tvsim {

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { if (f) std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void png_fail(png_structp png, png_const_charp msg) {
  auto* where = static_cast<std::string*>(png_get_error_ptr(png));
  if (where) *where = msg;
  png_longjmp(png, 1);
}
void png_warn(png_structp, png_const_charp) {}

int color_type(int channels) {
  switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 3: return PNG_COLOR_TYPE_RGB;
    case 4: return PNG_COLOR_TYPE_RGB_ALPHA;
  }
  throw std::runtime_error("PNG: unsupported channel count " + std::to_string(channels));
}

// libpng's setjmp error handling lives in functions without C++ objects that need
// destructors between setjmp and longjmp.
bool encode(std::FILE* f, const PngImage& img, int level, std::string& err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_fail, png_warn);
  if (!png) { err = "out of memory"; return false; }
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(std::size_t(img.height));
  const std::size_t stride = std::size_t(img.width) * std::size_t(img.channels) * std::size_t(img.bit_depth / 8);
  for (int y = 0; y < img.height; ++y)
    rows[std::size_t(y)] = const_cast<png_bytep>(img.data.data() + std::size_t(y) * stride);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_compression_level(png, level);
  png_set_filter(png, 0, level <= 3 ? PNG_FILTER_SUB : PNG_ALL_FILTERS);
  png_set_IHDR(png, info, png_uint_32(img.width), png_uint_32(img.height), img.bit_depth, color_type(img.channels),
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (img.bit_depth == 16) png_set_swap(png);  // PNG stores 16-bit samples big-endian
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool decode(std::FILE* f, PngImage& img, std::string& err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_fail, png_warn);
  if (!png) { err = "out of memory"; return false; }
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  png_set_expand(png);  // palette and low bit depths to 8-bit
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);
  png_read_update_info(png, info);
  img.width = int(png_get_image_width(png, info));
  img.height = int(png_get_image_height(png, info));
  img.channels = int(png_get_channels(png, info));
  img.bit_depth = int(png_get_bit_depth(png, info));
  const std::size_t stride = png_get_rowbytes(png, info);
  img.data.resize(stride * std::size_t(img.height));
  std::vector<png_bytep> rows(std::size_t(img.height));
  for (int y = 0; y < img.height; ++y) rows[std::size_t(y)] = img.data.data() + std::size_t(y) * stride;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}
}  // namespace

void write_png(const std::string& path, const PngImage& img, int level) {
  if (img.width <= 0 || img.height <= 0 ||
      img.data.size() != std::size_t(img.width) * std::size_t(img.height) * std::size_t(img.channels) * std::size_t(img.bit_depth / 8))
    throw std::runtime_error("PNG '" + path + "': image size does not match its data");
  const std::string tmp = path + ".tmp";
  std::string err;
  {
    File f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(errno));
    if (!encode(f.get(), img, level, err)) {
      f.reset();
      std::remove(tmp.c_str());
      throw std::runtime_error("PNG '" + path + "': " + err);
    }
    // A full disk may show only when the buffer is written out: at fflush or fclose. No
    // temporary is left behind whatever fails.
    const bool flushed = std::fflush(f.get()) == 0;
    const int flush_err = errno;
    const bool closed = std::fclose(f.release()) == 0;
    const int close_err = errno;
    if (!flushed || !closed) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + path + "': " + std::strerror(flushed ? close_err : flush_err));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

PngImage read_png(const std::string& path) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
  unsigned char sig[8] = {};
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw std::runtime_error("'" + path + "' is not a PNG file");
  std::rewind(f.get());
  PngImage img;
  std::string err;
  if (!decode(f.get(), img, err)) throw std::runtime_error("PNG '" + path + "': " + err);
  return img;
}

// ---------------------------------------------------------------- writer queue
PngWriterQueue::PngWriterQueue(std::size_t max_pending, int level)
    : max_pending_(std::max<std::size_t>(1, max_pending)), level_(level), worker_([this] { run(); }) {}

PngWriterQueue::~PngWriterQueue() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_work_.notify_all();
  worker_.join();
}

void PngWriterQueue::submit(std::string path, PngImage img) {
  std::unique_lock<std::mutex> lk(mu_);
  cv_space_.wait(lk, [this] { return jobs_.size() < max_pending_; });
  jobs_.push_back({std::move(path), std::move(img)});
  cv_work_.notify_one();
}

void PngWriterQueue::wait_idle() {
  std::unique_lock<std::mutex> lk(mu_);
  cv_idle_.wait(lk, [this] { return jobs_.empty() && !busy_; });
}

std::size_t PngWriterQueue::written() const {
  std::lock_guard<std::mutex> lk(mu_);
  return written_;
}

std::vector<std::string> PngWriterQueue::take_errors() {
  std::lock_guard<std::mutex> lk(mu_);
  return std::move(errors_);
}

void PngWriterQueue::run() {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    cv_work_.wait(lk, [this] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) {
      if (stop_) return;
      continue;
    }
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    cv_space_.notify_one();
    lk.unlock();
    std::string error;
    try {
      write_png(job.path, job.img, level_);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lk.lock();
    busy_ = false;
    if (error.empty()) ++written_;
    else if (errors_.size() < 20) errors_.push_back(error);
    if (jobs_.empty()) cv_idle_.notify_all();
  }
}

}  // namespace tvsim
