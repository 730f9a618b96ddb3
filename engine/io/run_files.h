// The files of a run directory (docs/run-directory.md): which of them tvsim wrote, and which
// of them a reader (report, plot, a campaign's resume and --collect) may open.
//
// manifest.json says it is a tvsim manifest ("format": "tvsim-run/1") and lists the run's
// outputs, relative to the run directory:
//
//   "outputs": {"files": ["summary.json", "manifest.json", "log.csv", ...],
//               "frame_dirs": ["frames/side"]}
//
// A frame directory holds the frames tvsim renders, named 000012.png, depth_000012.png and
// seg_000012.png (six digits or more). The manifest written when the run starts lists the
// files known then and the frame directories; the one written when it ends lists every
// file (videos and plots too); `tvsim report` and `tvsim plot` add what they write into the
// run directory. Besides those, a run directory may hold only the writer's lock
// (.tvsim.lock), the space it keeps for its summary (.tvsim.reserve) and the temporary
// name of a listed file being replaced (NAME.tmp, summary.json.crash).
//
// Everything in a run directory is input that anyone may have edited: these functions take
// only plain relative names (no "..", no absolute path, no empty or "." part) and open a
// file only when its real path (symbolic links resolved) is a regular file inside the real
// run directory.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tvsim {

constexpr const char* kRunFormat = "tvsim-run/1";
constexpr const char* kManifestFile = "manifest.json";
constexpr const char* kSummaryFile = "summary.json";
// The largest JSON file a reader of run directories parses (a summary, a manifest, a
// campaign's result or table): larger ones are refused, not read into memory.
constexpr std::size_t kMaxRunJsonBytes = 64u << 20;

struct RunOutputs {
  std::vector<std::string> files;       // relative paths
  std::vector<std::string> frame_dirs;  // relative directories of frames
  bool legacy = false;                  // a manifest without "outputs" (tvsim before 0.1): fixed names
};

// "plots/a.png", not "../a", "/a", "a//b", "./a", "a/." or "" (and no NUL, no backslash).
bool plain_relative_path(const std::string& rel);
// A plain file name: one part of plain_relative_path.
bool plain_file_name(const std::string& name);
// 000012.png, depth_000012.png, seg_000012.png.
bool frame_file_name(const std::string& name);

// A JSON file of at most kMaxRunJsonBytes; std::nullopt when it is absent, larger, not a
// regular file or not JSON (`why` says which, when given).
std::optional<nlohmann::json> read_run_json(const std::string& path, std::string* why = nullptr);

// dir's manifest.json when it is a tvsim manifest (the format above, or one written
// before it: an object with "versions": {"tvsim": ...}); dir's summary.json when it is a
// tvsim summary (an object with a string "status" and a "scene").
std::optional<nlohmann::json> read_tvsim_manifest(const std::string& dir);
bool holds_tvsim_summary(const std::string& dir);
// A tvsim run: a tvsim manifest or a tvsim summary.
bool is_run_directory(const std::string& dir);

// The outputs a manifest lists (entries that are not plain relative paths are dropped).
RunOutputs run_outputs(const nlohmann::json& manifest);

// Whether tvsim wrote the file (or directory) `rel` of a run with these outputs.
bool owned_by_run(const RunOutputs& out, const std::string& rel, bool is_dir);
// The first entry of dir (depth first, in name order) that the run did not write, as a
// relative path ("notes.txt", "frames/side/mine.txt", "inner/"); "" when there is none.
// A symbolic link is a stranger unless the run lists it (tvsim writes none).
std::string first_stranger(const std::string& dir, const RunOutputs& out);

// The real path of the run's file `rel` when the outputs list it (or it is a frame in a
// listed frame directory) and it is a regular file inside dir; "" otherwise.
std::string run_file(const std::string& dir, const RunOutputs& out, const std::string& rel);

// Adds `rel` files to manifest.json's outputs (written whole, atomically). No-op when dir
// holds no tvsim manifest. IoError when the manifest cannot be written.
void add_run_outputs(const std::string& dir, const std::vector<std::string>& rel);
// After writing `file` (a report, a plot): when it lies in a run directory (its folder or
// the one above), lists it there, so that --overwrite knows it is tvsim's. False when it
// is in no run directory or the manifest could not be written (then --overwrite refuses
// the directory, naming the file: nothing is lost).
bool note_written_into_run(const std::string& file);

}  // namespace tvsim
