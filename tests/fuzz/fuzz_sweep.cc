// libFuzzer target: the sweep reader and the case expansion on arbitrary text, and the study
// reader (the same conventions) with its levels and replicate draws. Bad input must be an
// InputError; anything else is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/campaign/study.h"
#include "engine/campaign/sweep.h"
#include "tvsim/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    tvsim::SweepSpec s = tvsim::parse_sweep_string(text, "/nonexistent-tvsim-fuzz-root/sweep.xml");
    const long n = tvsim::case_count(s);
    // Expand a few cases spread over the campaign (first, last, a middle one).
    for (long i : {0L, n / 2, n - 1})
      if (i >= 0 && i < n) (void)tvsim::expand_case(s, i);
    (void)tvsim::parameter_columns(s);
  } catch (const tvsim::InputError& e) {
    (void)e.what();
  }
  try {
    tvsim::StudySpec st = tvsim::parse_study_string(text, "/nonexistent-tvsim-fuzz-root/study.xml");
    const long levels = st.level_count();
    for (long l : {0L, levels - 1})
      if (l >= 0 && l < levels) (void)tvsim::level_sets(st, l), (void)tvsim::level_values(st, l);
    for (long r : {0L, st.replicates() - 1})
      if (r >= 0) (void)tvsim::replicate_sets(st, r);
  } catch (const tvsim::InputError& e) {
    (void)e.what();
  }
  return 0;
}
