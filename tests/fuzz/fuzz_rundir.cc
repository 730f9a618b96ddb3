// libFuzzer target: the readers of run directories (report, plot, the campaign page) on a
// run directory whose files come from the input. The input is up to four files separated by
// a line "--8<--": summary.json, manifest.json, log_columns.json and a campaign's
// results.json; the rest of the run (log.csv, a plot, frames, the scene's copy, a link to a
// secret file beside the run) is fixed (tests/common/rundir_mutation.h). A page that holds
// markup the report does not write, or the secret file, is a bug (trap), like a crash or an
// exception other than the readers' documented std::invalid_argument and runtime_error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/app/report.h"
#include "engine/render/plot.h"
#include "tests/common/rundir_mutation.h"

namespace fs = std::filesystem;

namespace {

fs::path work() {
  static const fs::path d = fs::temp_directory_path() / ("tvsim_fuzz_rundir_" + std::to_string(::getpid()));
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void check(const std::string& page) {
  const std::string html = read_all(page);
  const std::string why = tvsim::testing::page_problem(html);
  if (!why.empty() || html.find(tvsim::base64(tvsim::testing::kSecretMarker.substr(0, 24))) != std::string::npos) {
    std::fprintf(stderr, "fuzz_rundir: %s\n", why.empty() ? "the page embeds the secret file" : why.c_str());
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> parts(4);
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t b = 0, k = 0;
  while (k < parts.size()) {
    const std::size_t e = text.find("\n--8<--\n", b);
    parts[k++] = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    if (e == std::string::npos) break;
    b = e + 8;
  }
  const fs::path run = work() / "run";
  tvsim::testing::write_run(run, tvsim::testing::base_summary(), tvsim::testing::base_manifest());
  std::ofstream(run / "summary.json") << parts[0];
  if (k > 1) std::ofstream(run / "manifest.json") << parts[1];
  if (k > 2) std::ofstream(run / "log_columns.json") << parts[2];
  try {
    tvsim::ReportOptions ro;
    ro.out = (work() / "page.html").string();
    check(tvsim::write_run_report({run.string()}, ro));
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  try {
    tvsim::PlotRequest req;
    req.out_dir = (work() / "plots").string();
    req.width = 64;
    req.height = 48;
    for (const auto& f : tvsim::plot_runs({run.string()}, req))
      if (fs::path(f).parent_path() != fs::path(req.out_dir)) __builtin_trap();
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  if (k > 3) {
    const fs::path campaign = work() / "campaign";
    fs::create_directories(campaign);
    std::ofstream(campaign / "results.json") << parts[3];
    try {
      check(tvsim::write_campaign_report(campaign.string()));
    } catch (const std::invalid_argument&) {
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
