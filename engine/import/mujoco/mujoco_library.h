// MuJoCo, loaded when an MJCF model is first imported, never at start-up: tvsim links no
// MuJoCo library, so the tvsim command and libtvsim run every tvsim scene on a machine
// without MuJoCo; only MJCF import needs it (Debian: libmujoco2.2.2).
//
// The library is found by its soname (TVSIM_MUJOCO_SONAME, the one tvsim was built
// against) on the loader's path, or at the path in the environment variable
// TVSIM_MUJOCO_LIBRARY. Its version must be the one the headers describe (mjModel's
// layout depends on it): mj_version() == mjVERSION_HEADER.
#pragma once

#include <string>

#include <mujoco/mujoco.h>

namespace tvsim::mujoco_library {

struct Functions {
  mjModel* (*load_xml)(const char* filename, const mjVFS* vfs, char* error, int error_sz) = nullptr;
  void (*delete_model)(mjModel* m) = nullptr;
  int (*version)() = nullptr;
  // the virtual file system the model's files are handed over in
  void (*default_vfs)(mjVFS* vfs) = nullptr;
  int (*make_empty_file_vfs)(mjVFS* vfs, const char* filename, int filesize) = nullptr;
  void (*delete_vfs)(mjVFS* vfs) = nullptr;
  // MuJoCo's warning callback (a global of the library; null: MuJoCo prints to stdout and
  // appends to MUJOCO_LOG.TXT in the working directory)
  void (**user_warning)(const char* msg) = nullptr;
};

// The loaded library's functions; throws InputError at `file` (line 1, element "mjcf") when
// the library cannot be loaded, lacks a function, or has another version. Thread-safe.
const Functions& get(const std::string& file);

// Where the library is looked for (for messages and `tvsim list`).
std::string searched_name();

}  // namespace tvsim::mujoco_library
