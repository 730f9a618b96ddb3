// PNG files through libpng: 8-bit RGB frames, 16-bit grey depth images. Files are written
// to "<path>.tmp" and renamed, so a reader never sees half a frame.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tvsim {

struct PngImage {
  int width = 0, height = 0;
  int channels = 3;                    // 1 (grey), 3 (RGB), 4 (RGBA)
  int bit_depth = 8;                   // 8 or 16
  std::vector<std::uint8_t> data;      // rows top first; 16-bit samples in host order
};

// Compression level 1 and the Sub filter: about 4x faster than libpng's default for
// rendered frames, files about 1.5x larger. Throws std::runtime_error on I/O errors.
void write_png(const std::string& path, const PngImage& img, int compression_level = 1);
PngImage read_png(const std::string& path);  // 16-bit samples returned in host order

// Encodes and writes PNG files on one worker thread, in order. submit() blocks while
// `max_pending` images wait, so a slow disk bounds memory instead of growing it.
class PngWriterQueue {
 public:
  explicit PngWriterQueue(std::size_t max_pending = 6, int compression_level = 1);
  ~PngWriterQueue();  // drains the queue
  PngWriterQueue(const PngWriterQueue&) = delete;
  PngWriterQueue& operator=(const PngWriterQueue&) = delete;

  void submit(std::string path, PngImage img);
  void wait_idle();                         // every submitted image written
  std::size_t written() const;
  std::vector<std::string> take_errors();   // I/O errors seen by the worker

 private:
  void run();
  struct Job { std::string path; PngImage img; };
  mutable std::mutex mu_;
  std::condition_variable cv_work_, cv_space_, cv_idle_;
  std::deque<Job> jobs_;
  std::size_t max_pending_;
  int level_;
  bool busy_ = false, stop_ = false;
  std::size_t written_ = 0;
  std::vector<std::string> errors_;
  std::thread worker_;
};

}  // namespace tvsim
