#include "engine/io/hdf5_log.h"

#include <atomic>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <hdf5.h>

#include "engine/io/io_error.h"
#include "engine/io/log_backlog.h"

namespace tvsim {

namespace {

constexpr hsize_t kChunk = 1024;          // samples per chunk (8 kB)
constexpr std::size_t kRowsPerBlock = kHdf5RowsPerBlock;
constexpr std::size_t kMaxQueuedBlocks = kHdf5MaxQueuedBlocks;

// libhdf5 from Debian is built without its thread-safety option: every call goes
// through this lock, so several logs in one process (tests, campaigns) stay safe.
std::mutex& h5_lock() {
  static std::mutex m;
  return m;
}

void quiet_hdf5() {
  static bool done = false;
  if (!done) {
    // Before any other call: no clean-up at exit, which would try again to close a file
    // whose close failed (a full disk) and crash inside the library.
    H5dont_atexit();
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

// A file of `bytes` (allocated, not sparse); 0 or the errno.
int reserve_space(const std::string& path, std::size_t bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno;
  int err = ::posix_fallocate(fd, 0, off_t(bytes));
  if (err == EOPNOTSUPP || err == EINVAL) {
    const std::string zeros(64 * 1024, '\0');
    err = 0;
    for (std::size_t done = 0; done < bytes && err == 0; done += zeros.size())
      if (::write(fd, zeros.data(), std::min(zeros.size(), bytes - done)) < 0) err = errno;
  }
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) ::unlink(path.c_str());
  return err;
}

}  // namespace

std::string hdf5_name_problem(const std::string& channel) {
  if (channel.empty() || channel == "." || channel.find('/') != std::string::npos)
    return fmt::format("channel '{}' cannot be a dataset of log.h5 (an HDF5 name holds no '/' and is not '.' or "
                       "empty); leave it out of <log channels> or log it to csv only",
                       channel);
  return "";
}

struct Hdf5Log::Impl {
  std::string path;
  hid_t file = -1;
  std::vector<hid_t> sets;
  hsize_t length = 0;  // samples in every dataset (writer thread)
  std::atomic<long> flushed{0};  // rows in the file as of the last flush
  std::atomic<int> backlog{0};   // blocks handed over and not yet flushed (engine/io/log_backlog.h)
  std::string reserve;           // room for putting the file back after a failed write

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
  static constexpr std::size_t kFlushMargin = 64u << 10;  // room a flush's metadata may take

  // Appends one block of rows (row-major, `width` numbers per row) to every dataset, then
  // records the row count (the root attribute "rows") and flushes the file. On a failure
  // the space kept for it is freed and every dataset goes back to the last flush.
  void write_block(const std::vector<double>& block) {
    {
      std::lock_guard<std::mutex> lk(m);
      if (!err.empty()) return;
    }
    const hsize_t rows = block.size() / width;
    if (rows == 0) return;
    // HDF5 does not recover well from a write that fails halfway (a chunk it could not
    // write is not in its index, and cutting the dataset back then fails): the room for
    // the block is checked first, and a failure stops the log before any of it is written.
    if (const std::string why = no_room(std::size_t(rows) * width * sizeof(double)); !why.empty()) return fail(why);
    std::vector<double> col(rows);
    std::lock_guard<std::mutex> h5(h5_lock());
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // this thread too (a thread-safe libhdf5 keeps one per thread)
    const hsize_t new_length = length + rows;
    for (std::size_t j = 0; j < width; ++j)
      if (H5Dset_extent(sets[j], &new_length) < 0) return undo("cannot extend a dataset (disk full?)");
    std::string late;  // a write failed although the room was there (another writer took it)
    for (std::size_t j = 0; j < width; ++j) {
      for (hsize_t i = 0; i < rows; ++i) col[i] = block[i * width + j];
      Hid fspace(H5Dget_space(sets[j]), H5Sclose);
      const hsize_t start = length, count = rows;
      Hid mspace(H5Screate_simple(1, &count, nullptr), H5Sclose);
      if (fspace < 0 || mspace < 0 || H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0)
        return undo("cannot select rows of a dataset");
      if (H5Dwrite(sets[j], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, col.data()) >= 0) continue;
      // The room kept beside the file lets the block be finished (the file stays whole);
      // the log stops after it.
      if (reserve.empty()) return undo("a dataset write failed (disk full?)");
      free_reserve();
      late = "a dataset write failed (disk full?)";
      if (H5Dwrite(sets[j], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, col.data()) < 0) return undo(late);
    }
    if (!write_rows(new_length) || H5Fflush(file, H5F_SCOPE_LOCAL) < 0)
      return undo("cannot flush the file (disk full?)");
    length = new_length;
    flushed.store(long(length));
    if (!late.empty()) fail(late);
  }

  // Why `bytes` more (and the metadata of a flush) may not fit: the free space of the
  // file system (the room kept beside the file is not free) or the file size limit
  // (RLIMIT_FSIZE). "" when they fit.
  std::string no_room(std::size_t bytes) const {
    const std::size_t need = bytes + kFlushMargin;
    struct statvfs vfs {};
    const std::string dir = std::filesystem::path(path).parent_path().empty()
                                ? std::string(".")
                                : std::filesystem::path(path).parent_path().string();
    if (::statvfs(dir.c_str(), &vfs) == 0 && std::uintmax_t(vfs.f_bavail) * vfs.f_frsize < need)
      return std::strerror(ENOSPC);
    struct rlimit lim {};
    struct stat st {};
    if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && ::stat(path.c_str(), &st) == 0 &&
        std::uintmax_t(st.st_size) + need > std::uintmax_t(lim.rlim_cur))
      return std::strerror(EFBIG);
    return "";
  }

  bool write_rows(hsize_t n) {
    const long long v = static_cast<long long>(n);
    Hid attr(H5Aopen(file, "rows", H5P_DEFAULT), H5Aclose);
    return attr >= 0 && H5Awrite(attr, H5T_NATIVE_LLONG, &v) >= 0;
  }

  // A write failed (h5_lock held): the datasets and "rows" go back to the last flush,
  // with the room kept for that.
  void undo(const std::string& what) {
    fail(what);
    free_reserve();
    for (hid_t d : sets) H5Dset_extent(d, &length);
    write_rows(length);
  }

  void free_reserve() {
    if (reserve.empty()) return;
    ::unlink(reserve.c_str());
    reserve.clear();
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
      backlog.fetch_sub(1);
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
      ok = H5Fclose(file) >= 0 && ok;  // when it fails the library keeps the file; exit leaves it alone
      file = -1;
    }
    if (!ok) {
      std::lock_guard<std::mutex> lk(m);
      if (err.empty()) err = fmt::format("cannot close '{}' (disk full?)", path);
    }
    free_reserve();
  }
};

Hdf5Log::Hdf5Log(const std::string& path, std::vector<const Channel*> channels, double rate_hz)
    : impl_(std::make_unique<Impl>()), channels_(std::move(channels)), sampler_(channels_) {
  impl_->path = path;
  impl_->width = channels_.size() + 1;
  const std::vector<LogColumn> cols = log_columns(channels_);
  for (const LogColumn& c : cols)
    if (const std::string why = hdf5_name_problem(c.name); !why.empty()) throw std::invalid_argument(why);
  {
    std::lock_guard<std::mutex> h5(h5_lock());
    quiet_hdf5();
    Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    // Metadata is written at the flushes only (no evictions in between), raw data straight
    // to the file (no chunk cache): between two flushes the file on disk stays the one of
    // the last flush.
    Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    H5Pget_mdc_config(fapl, &mdc);
    mdc.evictions_enabled = false;
    mdc.incr_mode = H5C_incr__off;
    mdc.flash_incr_mode = H5C_flash_incr__off;
    mdc.decr_mode = H5C_decr__off;
    H5Pset_mdc_config(fapl, &mdc);
    H5Pset_cache(fapl, 0, 0, 0, 1.0);
    H5Pset_sieve_buf_size(fapl, 0);
    impl_->file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
    if (impl_->file < 0) throw IoError(fmt::format("cannot write '{}': cannot create the HDF5 file", path));
    try {
      write_string_attribute(impl_->file, "format", "tvsim-log/1");
      write_double_attribute(impl_->file, "rate", rate_hz);
      {
        Hid aspace(H5Screate(H5S_SCALAR), H5Sclose);
        const long long zero_rows = 0;
        Hid attr(H5Acreate2(impl_->file, "rows", H5T_STD_I64LE, aspace, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
        if (attr < 0 || H5Awrite(attr, H5T_NATIVE_LLONG, &zero_rows) < 0)
          throw std::runtime_error("cannot write attribute 'rows'");
      }
      const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = kChunk;
      Hid space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
      Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      H5Pset_chunk(dcpl, 1, &chunk);
      H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER);
      Hid lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
      H5Pset_create_intermediate_group(lcpl, 0);
      for (const LogColumn& c : cols) {
        hid_t d = H5Dcreate2(impl_->file, c.name.c_str(), H5T_IEEE_F64LE, space, lcpl, dcpl, H5P_DEFAULT);
        if (d < 0) throw std::runtime_error(fmt::format("cannot create dataset '{}'", c.name));
        impl_->sets.push_back(d);
        write_string_attribute(d, "unit", c.unit);
        write_string_attribute(d, "description", c.description);
      }
      // An empty log that opens, from the start.
      if (H5Fflush(impl_->file, H5F_SCOPE_LOCAL) < 0) throw std::runtime_error("cannot flush the new file (disk full?)");
      // Room to put the file back after a failed write (cutting a partial chunk writes it).
      impl_->reserve = (std::filesystem::path(path).parent_path() / kLogReserveName).string();
      const std::size_t room = std::min<std::size_t>(4u << 20, (64u << 10) + impl_->width * kRowsPerBlock * sizeof(double));
      if (const int e = reserve_space(impl_->reserve, room)) {
        impl_->reserve.clear();
        throw std::runtime_error(fmt::format("cannot keep {} kB for it: {}", room >> 10, std::strerror(e)));
      }
    } catch (const std::runtime_error& e) {
      if (!impl_->reserve.empty()) ::unlink(impl_->reserve.c_str());
      impl_->reserve.clear();
      for (hid_t d : impl_->sets) H5Dclose(d);
      impl_->sets.clear();
      H5Fclose(impl_->file);
      impl_->file = -1;
      throw IoError(fmt::format("cannot write '{}': {}", path, e.what()));
    }
  }
  block_.reserve(kRowsPerBlock * impl_->width);
  last_hand_over_ = std::chrono::steady_clock::now();
  register_log_backlog(&impl_->backlog);
  impl_->writer = std::thread([this] { impl_->loop(); });
}

Hdf5Log::~Hdf5Log() {
  try {
    close();
  } catch (...) {
  }
  unregister_log_backlog(&impl_->backlog);
}

long Hdf5Log::rows_written() const { return impl_->flushed.load(); }

void Hdf5Log::sample(double t) {
  const size_t at = block_.size();
  block_.resize(at + impl_->width);  // within the block's reserve: no allocation
  block_[at] = t;
  sampler_.sample(block_.data() + at + 1);
  row_added();
}

void Hdf5Log::append(double t, const double* values) {
  block_.push_back(t);
  block_.insert(block_.end(), values, values + (impl_->width - 1));
  row_added();
}

void Hdf5Log::row_added() {
  ++rows_;
  if (block_.size() >= kRowsPerBlock * impl_->width) {
    hand_over();
  } else if ((rows_ & 7) == 0 &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - last_hand_over_).count() >= kLogHoldSeconds) {
    hand_over();  // a slow run: its rows reach the file within kLogHoldSeconds
  }
}

void Hdf5Log::hand_over() {
  last_hand_over_ = std::chrono::steady_clock::now();
  if (block_.empty()) return;
  std::unique_lock<std::mutex> lk(impl_->m);
  impl_->done.wait(lk, [this] { return impl_->queue.size() < kMaxQueuedBlocks; });
  impl_->queue.push_back(std::move(block_));
  impl_->backlog.fetch_add(1);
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
  // Equal lengths: the shortest column's, and up to the last row whose time increases
  // (a kill during a flush may leave one dataset longer than another).
  std::size_t n = out.values.empty() ? 0 : out.values.front().size();
  for (const auto& v : out.values) n = std::min(n, v.size());
  if (H5Aexists(file, "rows") > 0) {
    Hid attr(H5Aopen(file, "rows", H5P_DEFAULT), H5Aclose);
    long long rows = 0;
    if (attr >= 0 && H5Aread(attr, H5T_NATIVE_LLONG, &rows) >= 0 && rows >= 0) n = std::min(n, std::size_t(rows));
  }
  for (std::size_t c = 0; c < out.names.size(); ++c)
    if (out.names[c] == "time")
      for (std::size_t i = 1; i < n; ++i)
        if (!(out.values[c][i] > out.values[c][i - 1])) {
          n = i;
          break;
        }
  for (auto& v : out.values) v.resize(n);
  return out;
}

}  // namespace tvsim
