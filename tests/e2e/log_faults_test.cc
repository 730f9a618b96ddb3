// The logs under faults (docs/run-directory.md, "The log under faults"): a full disk and a
// file size limit end the run with an I/O error and a log.h5 that opens; after a crash
// or SIGKILL, log.csv and log.h5 hold every row up to the last flush, and the rows lost
// are within the documented bound. The HDF5 files are read with the HDF5 project's own
// tools (h5ls, h5dump), not with tvsim's reader.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/io/csv_log.h"
#include "engine/io/hdf5_log.h"
#include "tests/e2e/cli_helpers.h"
#include "tests/e2e/small_disk.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;
using nlohmann::json;
using tvsim::kCsvMaxQueuedBlocks;
using tvsim::kCsvRowsPerBlock;
using tvsim::kHdf5MaxQueuedBlocks;
using tvsim::kHdf5RowsPerBlock;

namespace {

json summary_of(const fs::path& d) { return json::parse(read_file(d / "summary.json")); }

std::string sh(const std::string& cmd, int* code = nullptr) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  if (code) *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

bool have_hdf5_tools() { return std::system("command -v h5ls >/dev/null 2>&1 && command -v h5dump >/dev/null 2>&1") == 0; }

#define REQUIRE_HDF5_TOOLS() \
  if (!have_hdf5_tools()) GTEST_SKIP() << "h5ls and h5dump are not installed (Debian package hdf5-tools)"

// What HDF5's tools see in log.h5: whether it opens, each dataset's length, the time
// column and the "rows" attribute.
struct H5View {
  bool opens = false;
  std::map<std::string, long> lengths;
  std::vector<double> time;
  long rows = -1;
  std::string error;
};

H5View view(const fs::path& file) {
  H5View v;
  int code = 0;
  const std::string ls = sh("h5ls '" + file.string() + "'", &code);
  if (code != 0) {
    v.error = ls;
    return v;
  }
  v.opens = true;
  const std::regex line(R"(^(\S+)\s+Dataset \{(\d+)/Inf\}$)");
  std::istringstream in(ls);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_match(l, m, line)) v.lengths[m[1]] = std::stol(m[2]);
  }
  const std::string dump = sh("h5dump -d /time -m %.17g -y -w 0 '" + file.string() + "'");
  const auto data = dump.find("DATA {");
  if (data != std::string::npos) {
    const auto end = dump.find('}', data);
    std::istringstream nums(dump.substr(data + 6, end - data - 6));
    for (std::string x; std::getline(nums, x, ',');)
      if (x.find_first_not_of(" \n") != std::string::npos) v.time.push_back(std::stod(x));
  }
  const std::string attr = sh("h5dump -a /rows '" + file.string() + "'");
  const auto r = attr.find("(0): ");
  if (r != std::string::npos) v.rows = std::stol(attr.substr(r + 5));
  return v;
}

// A log.h5 that opens, whose datasets all hold `rows` rows, whose time column is
// 0, dt, 2 dt, ... (no zeros of a chunk that never reached the file), and whose "rows"
// attribute agrees.
void expect_whole_h5(const fs::path& file, long rows, double dt, const std::string& what) {
  const H5View v = view(file);
  ASSERT_TRUE(v.opens) << what << ": log.h5 does not open: " << v.error;
  ASSERT_FALSE(v.lengths.empty()) << what;
  for (const auto& [name, n] : v.lengths) EXPECT_EQ(n, rows) << what << ": dataset " << name;
  EXPECT_EQ(v.rows, rows) << what << ": the rows attribute";
  ASSERT_EQ(long(v.time.size()), rows) << what;
  for (long i = 0; i < rows; ++i)
    if (std::abs(v.time[std::size_t(i)] - double(i) * dt) > 1e-9) {
      ADD_FAILURE() << what << ": time[" << i << "] = " << v.time[std::size_t(i)];
      break;
    }
}

// Whole CSV rows: the number of complete data rows (each ending in a newline with the
// header's field count); `cut` tells whether the file ends with a partial line.
long csv_rows(const fs::path& log, bool* cut) {
  const std::string text = read_file(log);
  *cut = !text.empty() && text.back() != '\n';
  auto rows = lines(text);
  auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  for (const auto& r : rows) EXPECT_EQ(fields(r), fields(rows.at(0))) << log << ": " << r;
  return long(rows.size()) - 1;
}

std::vector<std::string> hostile(const std::string& how, const std::string& at, const std::string& format,
                                 const fs::path& out) {
  return {"run", fixture("scenes/e2e_hostile_log.xml"), "--quiet", "--set", std::string("plugin=") + TVSIM_HOSTILE_PLUGIN,
          "--allow-root", fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string(), "--set", "how=" + how, "--set",
          "at=" + at, "--set", "format=" + format, "--out", out.string()};
}

constexpr double kDt = 1e-4;  // e2e_hostile_log.xml
long steps_before(double at) { return long(std::ceil(at / kDt)); }  // rows sampled before the step that ends it

// With log format hdf5 a full disk crashed the process in HDF5's close
// (exit 139) and left a log.h5 that did not open, while the summary gave its row count.
TEST(LogFaults, AFullDiskEndsAnHdf5LogWithAnIoErrorAndAFileThatOpens) {
  REQUIRE_HDF5_TOOLS();
  SmallDisk disk("h5_full");
  REQUIRE_SMALL_DISK(disk);
  for (const char* format : {"hdf5", "csv hdf5"}) {
    for (long free_kb : {2000L, 1000L, 500L}) {
      disk.fill_leaving(free_kb);
      const auto out = disk.dir() / "run";
      auto r = run_tvsim("run " + fixture("scenes/e2e_big_log_h5.xml") + " --quiet --set 'format=" + format +
                             "' --out " + out.string(), "h5full");
      const std::string what = fmt::format("{}, {} kB free", format, free_kb);
      EXPECT_EQ(r.exit_code, 3) << what << ": " << r.err;
      if (!fs::exists(out / "summary.json")) {  // no room to start: nothing is left behind
        EXPECT_FALSE(fs::exists(out)) << what;
        EXPECT_THAT(r.err, HasSubstr("No space left on device")) << what;
        EXPECT_NE(free_kb, 2000) << what << ": " << r.err;
        continue;
      }
      json s = summary_of(out);
      EXPECT_EQ(s["status"], "io_error") << what;
      const long rows = s["log"]["rows"].get<long>();
      expect_whole_h5(out / "log.h5", rows, 1e-4, what);
      bool cut = false;
      if (fs::exists(out / "log.csv")) {
        EXPECT_GE(csv_rows(out / "log.csv", &cut), rows) << what;
      }
      EXPECT_FALSE(cut) << what;
      std::error_code ec;
      fs::remove_all(out, ec);
    }
  }
}

// A file size limit (ulimit -f) killed the run with SIGXFSZ: summary
// "running", half a row.
TEST(LogFaults, AFileSizeLimitIsAnIoError) {
  for (const char* format : {"csv", "hdf5"}) {
    if (std::string(format) == "hdf5" && !have_hdf5_tools()) continue;
    auto root = fresh_dir(std::string("fsize_") + format);
    auto out = root / "run";
    std::vector<std::string> args{"run", fixture("scenes/e2e_big_log_h5.xml"), "--quiet", "--set",
                                  std::string("format=") + format, "--out", out.string()};
    const std::string bin = tvsim_binary();
    pid_t pid = fork();
    if (pid == 0) {
      struct rlimit lim {1L << 20, 1L << 20};  // 1 MiB per file
      setrlimit(RLIMIT_FSIZE, &lim);
      FILE* e = std::freopen((root / "stderr").c_str(), "w", stderr);
      (void)e;
      std::vector<char*> argv{const_cast<char*>(bin.c_str())};
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    const int status = wait_status(pid);
    ASSERT_TRUE(WIFEXITED(status)) << format << ": killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 3) << format << ": " << read_file(root / "stderr");
    json s = summary_of(out);
    EXPECT_EQ(s["status"], "io_error") << format;
    EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("File too large")) << format;
    const long rows = s["log"]["rows"].get<long>();
    EXPECT_GT(rows, 100) << format;
    if (std::string(format) == "csv") {
      bool cut = false;
      EXPECT_EQ(csv_rows(out / "log.csv", &cut), rows);
      EXPECT_FALSE(cut);
    } else {
      expect_whole_h5(out / "log.h5", rows, 1e-4, format);
    }
  }
}

// After SIGKILL log.h5 did not open ("whole rows" held only for CSV). The
// plugin kills the process at a known step, so the rows lost are counted exactly.
TEST(LogFaults, AfterSigkillBothLogsHoldEveryRowUpToTheLastFlush) {
  REQUIRE_HDF5_TOOLS();
  const long h5_bound = long((kHdf5MaxQueuedBlocks + 2) * kHdf5RowsPerBlock);
  const long csv_bound = long((kCsvMaxQueuedBlocks + 2) * kCsvRowsPerBlock);
  long h5_worst = 0, csv_worst = 0;
  int cut_lines = 0, trials = 0;
  for (const char* at : {"0.30005", "0.61005", "0.90015", "1.20005"}) {
    auto root = fresh_dir("h5_kill");
    auto out = root / "run";
    const int status = wait_status(spawn_tvsim(hostile("kill", at, "csv hdf5", out), root));
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << at << ": " << read_file(root / "stderr");
    const long sampled = steps_before(std::stod(at));
    const H5View v = view(out / "log.h5");
    ASSERT_TRUE(v.opens) << at << ": " << v.error;
    ASSERT_GE(v.rows, 0) << at;
    expect_whole_h5(out / "log.h5", v.rows, kDt, std::string("kill at ") + at);
    EXPECT_LE(sampled - v.rows, h5_bound) << at;
    h5_worst = std::max(h5_worst, sampled - v.rows);
    bool cut = false;
    const long rows = csv_rows(out / "log.csv", &cut);
    cut_lines += cut;
    ++trials;
    EXPECT_LE(sampled - rows, csv_bound) << at;
    csv_worst = std::max(csv_worst, sampled - rows);
    EXPECT_EQ(summary_of(out)["status"], "running");
  }
  RecordProperty("hdf5_rows_lost_worst", int(h5_worst));
  RecordProperty("csv_rows_lost_worst", int(csv_worst));
  std::printf("after SIGKILL: at most %ld rows lost in log.h5 (bound %ld), %ld in log.csv (bound %ld); %d of %d CSV "
              "logs end in a cut line\n",
              h5_worst, h5_bound, csv_worst, csv_bound, cut_lines, trials);
}

// A crashing plugin tore the CSV log (a cut last line about 1 in 35 tries, up
// to ~460 rows lost). Now the crash handler waits for the writer: whole rows, and fewer
// than one block lost.
TEST(LogFaults, ACrashingPluginLosesLessThanOneBlockAndCutsNoRow) {
  long worst = 0;
  for (int i = 0; i < 12; ++i) {
    const std::string at = fmt::format("{:.5f}", 0.20005 + 0.0731 * i);
    const char* how = i % 2 ? "segv" : "abort";
    const char* format = i % 3 == 0 ? "csv hdf5" : "csv";
    auto root = fresh_dir("crash_bound");
    auto out = root / "run";
    const int status = wait_status(spawn_tvsim(hostile(how, at, format, out), root));
    ASSERT_TRUE(WIFSIGNALED(status)) << at << ": " << read_file(root / "stderr");
    bool cut = false;
    const long rows = csv_rows(out / "log.csv", &cut);
    EXPECT_FALSE(cut) << how << " at " << at;
    const long lost = steps_before(std::stod(at)) - rows;
    EXPECT_GE(lost, 0);
    EXPECT_LT(lost, long(kCsvRowsPerBlock)) << how << " at " << at;
    worst = std::max(worst, lost);
    EXPECT_EQ(summary_of(out)["status"], "crashed");
    if (std::string(format) == "csv hdf5" && have_hdf5_tools()) {
      const H5View v = view(out / "log.h5");
      EXPECT_TRUE(v.opens) << at << ": " << v.error;
      EXPECT_LT(steps_before(std::stod(at)) - v.rows, long(kHdf5RowsPerBlock)) << at;
    }
  }
  RecordProperty("csv_rows_lost_on_crash_worst", int(worst));
  std::printf("crash in a plugin: at most %ld rows lost in log.csv (bound %zu)\n", worst, kCsvRowsPerBlock - 1);
}

}  // namespace
