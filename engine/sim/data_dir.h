// Where tvsim's shipped data lives: the directory that holds scenes/ and assets/.
//
// An installed tvsim finds it next to its library (<prefix>/share/tvsim for
// <prefix>/lib/libtvsim.so, whatever the prefix), so installed scenes run from any
// working directory without the source tree. A build that is not installed uses the
// source tree. TVSIM_DATA_DIR in the environment overrides both.
#pragma once

#include <string>

namespace tvsim {

// Absolute path without a trailing slash; "" when none of the places exists.
std::string data_dir();

}  // namespace tvsim
