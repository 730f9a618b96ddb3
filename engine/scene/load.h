// The scene reader: XML scene files -> SceneSpec (plain data, every value with its file and
// line). The format is documented in scenes/README.md. Every error is an InputError that
// reads "file:line: error: <element>: what was expected", naming the included file when the
// mistake is in one.
#pragma once

#include "tvsim/export.h"
#include <map>
#include <string>
#include <vector>

#include "engine/spec/model_import.h"
#include "engine/spec/spec.h"

namespace tvsim {

struct LoadOptions {
  // --set name=value: a declared <param>, or a built-in setting physics.ATTR, log.ATTR,
  // camera.NAME.ATTR (that attribute of <physics>, <log>, the camera; scenes/README.md).
  std::map<std::string, std::string> overrides;
  // Include, mesh and plugin paths must resolve (after realpath) under one of these
  // directories; empty = no restriction. The CLI passes the scene's directory, the
  // repository's assets/ and every --allow-root.
  std::vector<std::string> allowed_roots;
  // A relative path (include, mesh, imported model) that does not exist next to the file
  // naming it is looked up relative to each of these in turn (never a plugin library). The CLI passes the shipped scenes'
  // directory, so a shipped scene copied anywhere still finds the shipped ../assets/.
  std::vector<std::string> search_dirs;
  // Turns <multibody urdf="..."/> and <multibody mjcf="..."/> into multibodies (the
  // command line passes engine/import's); without one such scenes are refused.
  ModelImporter import_model;
  std::vector<std::string> package_path;  // roots for package:// URIs in imported models
};

// Reads and validates a scene file and everything it includes.
SceneSpec load_scene(const std::string& path, const LoadOptions& opt = {});

// The same from text; includes are resolved relative to virtual_path's directory and
// errors in the text name virtual_path. Never crashes on any input (used by the fuzzer).
SceneSpec parse_scene_string(const std::string& xml, const std::string& virtual_path,
                             const LoadOptions& opt = {});

// Hex SHA-256 over the bytes of every file in load order and the --set overrides
// (manifest.json's scene hash): equal hashes mean the same scene text and settings.
TVSIM_API std::string scene_hash(const SceneSpec& spec);

}  // namespace tvsim
