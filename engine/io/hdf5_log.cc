#include "engine/io/hdf5_log.h"

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <hdf5.h>

namespace tvsim {

namespace {

constexpr hsize_t kChunk = 4096;          // samples per chunk
constexpr std::size_t kRowsPerBlock = 4096;  // rows handed to the writer at once
constexpr std::size_t kMaxQueuedBlocks = 4;
constexpr unsigned kDeflateLevel = 4;

// libhdf5 from Debian is built without its thread-safety option: every call goes
// through this lock, so several logs in one process (tests, campaigns) stay safe.
std::mutex& h5_lock() {
  static std::mutex m;
  return m;
}

void quiet_hdf5() {
  static bool done = false;
  if (!done) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by us, not printed by the library
    done = true;
  }
}

// RAII for an hid_t with its close function.
struct Hid {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Hid(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Hid() { if (id >= 0 && close) close(id); }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  operator hid_t() const { return id; }
};

void write_string_attribute(hid_t obj, const char* name, const std::string& value) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr < 0) throw std::runtime_error(fmt::format("cannot create attribute '{}'", name));
  const char* p = value.c_str();
  if (H5Awrite(attr, type, &p) < 0) throw std::runtime_error(fmt::format("cannot write attribute '{}'", name));
}

void write_double_attribute(hid_t obj, const char* name, double value) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(obj, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr < 0 || H5Awrite(attr, H5T_NATIVE_DOUBLE, &value) < 0)
    throw std::runtime_error(fmt::format("cannot write attribute '{}'", name));
}

std::string read_string_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "";
  Hid attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Hid ftype(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(ftype) != H5T_STRING) return "";
  if (H5Tis_variable_str(ftype) > 0) {
    Hid mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype, H5T_VARIABLE);
    H5Tset_cset(mtype, H5Tget_cset(ftype));
    char* p = nullptr;
    if (H5Aread(attr, mtype, &p) < 0 || !p) return "";
    std::string s(p);
    Hid space(H5Aget_space(attr), H5Sclose);
    H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(ftype);
  std::string s(n, '\0');
  if (H5Aread(attr, ftype, s.data()) < 0) return "";
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

}  // namespace

struct Hdf5Log::Impl {
  std::string path;
  hid_t file = -1;
  std::vector<hid_t> sets;
  hsize_t length = 0;  // samples in every dataset

  mutable std::mutex m;
  std::condition_variable work, done;
  std::deque<std::vector<double>> queue;
  bool busy = false, stop = false;
  std::string err;
  std::thread writer;
  std::size_t width = 1;

  void fail(const std::string& what) {
    std::lock_guard<std::mutex> lk(m);
    if (err.empty()) err = fmt::format("cannot write '{}': {}", path, what);
  }

  // Appends one block of rows (row-major, `width` numbers per row) to every dataset.
  void write_block(const std::vector<double>& block) {
    {
      std::lock_guard<std::mutex> lk(m);
      if (!err.empty()) return;
    }
    const hsize_t rows = block.size() / width;
    if (rows == 0) return;
    std::vector<double> col(rows);
    std::lock_guard<std::mutex> h5(h5_lock());
    const hsize_t new_length = length + rows;
    for (std::size_t j = 0; j < width; ++j) {
      for (hsize_t i = 0; i < rows; ++i) col[i] = block[i * width + j];
      if (H5Dset_extent(sets[j], &new_length) < 0) return fail("cannot extend a dataset (disk full?)");
      Hid fspace(H5Dget_space(sets[j]), H5Sclose);
      const hsize_t start = length, count = rows;
      Hid mspace(H5Screate_simple(1, &count, nullptr), H5Sclose);
      if (fspace < 0 || mspace < 0 || H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
          H5Dwrite(sets[j], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, col.data()) < 0)
        return fail("a dataset write failed (disk full?)");
    }
    length = new_length;
  }

  void loop() {
    std::unique_lock<std::mutex> lk(m);
    for (;;) {
      work.wait(lk, [this] { return stop || !queue.empty(); });
      if (queue.empty()) return;
      std::vector<double> block = std::move(queue.front());
      queue.pop_front();
      busy = true;
      lk.unlock();
      write_block(block);
      lk.lock();
      busy = false;
      done.notify_all();
    }
  }

  void close_file() {
    std::lock_guard<std::mutex> h5(h5_lock());
    bool ok = true;
    for (hid_t d : sets) ok = H5Dclose(d) >= 0 && ok;
    sets.clear();
    if (file >= 0) {
      ok = H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0 && ok;
      ok = H5Fclose(file) >= 0 && ok;
      file = -1;
    }
    if (!ok) {
      std::lock_guard<std::mutex> lk(m);
      if (err.empty()) err = fmt::format("cannot close '{}' (disk full?)", path);
    }
  }
};

Hdf5Log::Hdf5Log(const std::string& path, std::vector<const Channel*> channels, double rate_hz)
    : impl_(std::make_unique<Impl>()), channels_(std::move(channels)), sampler_(channels_) {
  impl_->path = path;
  impl_->width = channels_.size() + 1;
  const std::vector<LogColumn> cols = log_columns(channels_);
  {
    std::lock_guard<std::mutex> h5(h5_lock());
    quiet_hdf5();
    Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    impl_->file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    if (impl_->file < 0) throw std::runtime_error(fmt::format("cannot write '{}': cannot create the HDF5 file", path));
    try {
      write_string_attribute(impl_->file, "format", "tvsim-log/1");
      write_double_attribute(impl_->file, "rate", rate_hz);
      const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = kChunk;
      Hid space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
      Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      H5Pset_chunk(dcpl, 1, &chunk);
      H5Pset_shuffle(dcpl);
      H5Pset_deflate(dcpl, kDeflateLevel);
      Hid lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
      H5Pset_create_intermediate_group(lcpl, 0);
      for (const LogColumn& c : cols) {
        if (c.name.find('/') != std::string::npos || c.name == ".")
          throw std::runtime_error(fmt::format("channel '{}' cannot name an HDF5 dataset ('/')", c.name));
        hid_t d = H5Dcreate2(impl_->file, c.name.c_str(), H5T_IEEE_F64LE, space, lcpl, dcpl, H5P_DEFAULT);
        if (d < 0) throw std::runtime_error(fmt::format("cannot create dataset '{}'", c.name));
        impl_->sets.push_back(d);
        write_string_attribute(d, "unit", c.unit);
        write_string_attribute(d, "description", c.description);
      }
    } catch (const std::runtime_error& e) {
      for (hid_t d : impl_->sets) H5Dclose(d);
      impl_->sets.clear();
      H5Fclose(impl_->file);
      impl_->file = -1;
      throw std::runtime_error(fmt::format("cannot write '{}': {}", path, e.what()));
    }
  }
  block_.reserve(kRowsPerBlock * impl_->width);
  impl_->writer = std::thread([this] { impl_->loop(); });
}

Hdf5Log::~Hdf5Log() {
  try {
    close();
  } catch (...) {
  }
}

void Hdf5Log::sample(double t) {
  const size_t at = block_.size();
  block_.resize(at + impl_->width);
  block_[at] = t;
  sampler_.sample(block_.data() + at + 1);
  ++rows_;
  if (block_.size() >= kRowsPerBlock * impl_->width) hand_over();
}

void Hdf5Log::append(double t, const double* values) {
  block_.push_back(t);
  block_.insert(block_.end(), values, values + (impl_->width - 1));
  ++rows_;
  if (block_.size() >= kRowsPerBlock * impl_->width) hand_over();
}

void Hdf5Log::hand_over() {
  if (block_.empty()) return;
  std::unique_lock<std::mutex> lk(impl_->m);
  impl_->done.wait(lk, [this] { return impl_->queue.size() < kMaxQueuedBlocks; });
  impl_->queue.push_back(std::move(block_));
  block_ = {};
  block_.reserve(kRowsPerBlock * impl_->width);
  lk.unlock();
  impl_->work.notify_one();
}

void Hdf5Log::flush() {
  if (!impl_->writer.joinable()) {
    if (!error().empty()) throw std::runtime_error(error());
    return;
  }
  hand_over();
  std::unique_lock<std::mutex> lk(impl_->m);
  impl_->done.wait(lk, [this] { return impl_->queue.empty() && !impl_->busy; });
  if (!impl_->err.empty()) throw std::runtime_error(impl_->err);
  lk.unlock();
  std::lock_guard<std::mutex> h5(h5_lock());
  if (impl_->file >= 0 && H5Fflush(impl_->file, H5F_SCOPE_GLOBAL) < 0) {
    impl_->fail("cannot flush (disk full?)");
    throw std::runtime_error(error());
  }
}

void Hdf5Log::close() {
  if (impl_->writer.joinable()) {
    hand_over();
    {
      std::lock_guard<std::mutex> lk(impl_->m);
      impl_->stop = true;
    }
    impl_->work.notify_all();
    impl_->writer.join();
    impl_->close_file();
  }
  if (!error().empty()) throw std::runtime_error(error());
}

bool Hdf5Log::failed() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return !impl_->err.empty();
}

std::string Hdf5Log::error() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->err;
}

std::vector<std::string> Hdf5Log::files() const {
  return {std::filesystem::path(impl_->path).filename().string()};
}

Hdf5Columns read_hdf5_log(const std::string& path) {
  std::lock_guard<std::mutex> h5(h5_lock());
  quiet_hdf5();
  Hdf5Columns out;
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file < 0) throw std::runtime_error(fmt::format("cannot read '{}': not an HDF5 file", path));
  H5G_info_t info;
  if (H5Gget_info(file, &info) < 0) throw std::runtime_error(fmt::format("cannot read '{}'", path));
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    H5_index_t index = H5_INDEX_CRT_ORDER;
    ssize_t len = H5Lget_name_by_idx(file, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) {  // a file written without creation order: name order
      index = H5_INDEX_NAME;
      len = H5Lget_name_by_idx(file, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    }
    if (len < 0) throw std::runtime_error(fmt::format("cannot read '{}': dataset {}", path, i));
    std::string name(std::size_t(len) + 1, '\0');
    H5Lget_name_by_idx(file, ".", index, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(std::size_t(len));
    Hid d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (d < 0) continue;  // not a dataset
    Hid space(H5Dget_space(d), H5Sclose);
    if (H5Sget_simple_extent_ndims(space) != 1) continue;
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    std::vector<double> v(n);
    if (n > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw std::runtime_error(fmt::format("cannot read '{}': dataset '{}'", path, name));
    out.names.push_back(name);
    out.units.push_back(read_string_attribute(d, "unit"));
    out.descriptions.push_back(read_string_attribute(d, "description"));
    out.values.push_back(std::move(v));
  }
  return out;
}

}  // namespace tvsim
