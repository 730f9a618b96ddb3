// JSON and text files written whole: to a temporary name beside the file, then renamed, so
// a reader (or a killed run) sees the old file or the new one, never half of one. Every
// write, close and rename is checked: a failure throws IoError naming the file (not the
// temporary) and the system's reason, and leaves no temporary behind.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace tvsim {

// Strings that are not valid UTF-8 are written with U+FFFD in place of the bad bytes
// (JSON needs UTF-8; the command line refuses such paths before a run, this is the last
// guard).
void write_json_file(const std::string& path, const nlohmann::json& j);
nlohmann::json read_json_file(const std::string& path);
// Same for any text.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace tvsim
