// A plugin that claims another API version: the host must refuse it and register nothing.
#include "tvsim/controller.h"

extern "C" __attribute__((visibility("default"))) int tvsim_plugin_entry(int, tvsim::ControllerRegistry*) {
  return TVSIM_PLUGIN_API_VERSION + 1;
}
