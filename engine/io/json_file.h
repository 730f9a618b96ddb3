// JSON files written whole: to a temporary name, then renamed, so a reader (or a killed
// run) never sees half a file.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace tvsim {

void write_json_file(const std::string& path, const nlohmann::json& j);
nlohmann::json read_json_file(const std::string& path);
// Same for any text.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace tvsim
