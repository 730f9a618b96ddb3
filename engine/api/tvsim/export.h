// TVSIM_API: what libtvsim.so exports. The library is compiled with hidden visibility
// (cmake: CXX_VISIBILITY_PRESET hidden), so only what is marked TVSIM_API is part of its
// ABI: the plugin API (these headers), the test kit (tvsim/testing.h) and the entry point
// of the tvsim command. Mark a class (`class TVSIM_API Name`) or a free function
// (`TVSIM_API void f();`) that code outside the library calls; see docs/architecture.md.
#pragma once

#if defined(_WIN32)
#define TVSIM_API
#else
#define TVSIM_API __attribute__((visibility("default")))
#endif
