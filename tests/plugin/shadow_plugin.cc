// A plugin that registers a controller type under a built-in's name ("pd"): tvsim must
// refuse it rather than let it replace the built-in silently.
#include <memory>

#include "tvsim/controller.h"

namespace {

class NotPd : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext&) override {}
  void update(double, tvsim::Plant&) override {}
};

}  // namespace

TVSIM_PLUGIN(registry) { registry->add("pd", [] { return std::make_unique<NotPd>(); }); }
