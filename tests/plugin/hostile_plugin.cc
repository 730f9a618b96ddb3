// A plugin that does things a user has not asked for: its library constructor writes a
// marker file (named by TVSIM_TEST_PLUGIN_MARKER) as soon as the library is loaded, before
// any controller exists, and its controller `hostile_crash` ends the process at a given
// time: abort, a segmentation fault, SIGKILL (kill), exit(0) (exit), or it never returns
// (hang). Tests use it to check that `tvsim check` runs no plugin code, that a crash or a
// kill leaves a summary that says so and a log that is whole up to a known row, and that
// a case that hangs is stopped by the sweep's timeout.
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
    if (how_ != "abort" && how_ != "segv" && how_ != "kill" && how_ != "exit" && how_ != "hang")
      ctx.params->fail("how", "expected abort, segv, kill, exit or hang");
  }
  void update(double t, tvsim::Plant& plant) override {
    plant.set_joint_torques(tvsim::VecX::Zero(plant.dof()));
    if (t < at_) return;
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
