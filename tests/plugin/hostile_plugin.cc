// A plugin that does things a user has not asked for: its library constructor writes a
// marker file (named by TVSIM_TEST_PLUGIN_MARKER) as soon as the library is loaded, before
// any controller exists, and its controller `hostile_crash` ends the process at a given
// time: abort, a segmentation fault, SIGKILL (kill), exit(0) (exit), or it never returns
// (hang), or nothing (none); with channel="NAME" it declares a channel of that name.
// Tests use it to check that `tvsim check` runs no plugin code, that a crash or a kill
// leaves a summary that says so and a log that is whole up to a known row, that a case
// that hangs is stopped by the sweep's timeout, and which channel names a log refuses.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "tvsim/controller.h"

namespace {

__attribute__((constructor)) void write_marker() {
  if (const char* path = std::getenv("TVSIM_TEST_PLUGIN_MARKER")) {
    if (std::FILE* f = std::fopen(path, "w")) {
      std::fputs("the plugin's constructor ran\n", f);
      std::fclose(f);
    }
  }
}

class Crash : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext& ctx) override {
    at_ = ctx.params->number("at");
    how_ = ctx.params->string("how", "abort");
    if (how_ != "abort" && how_ != "segv" && how_ != "kill" && how_ != "exit" && how_ != "hang" && how_ != "none")
      ctx.params->fail("how", "expected abort, segv, kill, exit, hang or none");
    // A channel of any name the scene asks for (to test the names a log refuses).
    const std::string channel = ctx.params->string("channel", "none");
    if (channel != "none") ctx.channels->add(channel, "", [] { return 0.0; });
  }
  void update(double t, tvsim::Plant& plant) override {
    plant.set_joint_torques(tvsim::VecX::Zero(plant.dof()));
    if (t < at_ || how_ == "none") return;
    if (how_ == "abort") std::abort();
    if (how_ == "kill") ::raise(SIGKILL);
    if (how_ == "exit") std::exit(0);
    if (how_ == "hang")
      for (;;) ::pause();
    ::raise(SIGSEGV);
  }

 private:
  double at_ = 0.0;
  std::string how_;
};

}  // namespace

TVSIM_PLUGIN(registry) { registry->add("hostile_crash", [] { return std::make_unique<Crash>(); }); }
