// Regressor models belong to the controllers registered with them (regressor.h), not to the
// process: a model added for one registry is unknown to another, and the built-in
// registry is never changed by it.
#include <gtest/gtest.h>

#include "controllers/builtin.h"
#include "controllers/manipulator/manipulator.h"
#include "controllers/manipulator/regressor.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

// The single link with the inertia written as 2 x a parameter (a model a user might add).
class HalfInertiaLink : public RegressorModel {
 public:
  int dof() const override { return 1; }
  int num_params() const override { return 1; }
  std::vector<std::string> param_names() const override { return {"half_Ihat"}; }
  MatX Y1(const VecX&, const VecX&, const VecX&, const VecX& qr_ddot) const override {
    return MatX::Constant(1, 1, 2.0 * qr_ddot[0]);
  }
  MatX Y2(const VecX&, const VecX& v) const override { return MatX::Constant(1, 1, 2.0 * v[0]); }
  VecX known_torque(const VecX&, const VecX&, const VecX&) const override { return VecX::Zero(1); }
};

std::unique_ptr<Controller> init_taylor(const ControllerRegistry& reg, Plant& plant, const ParamMap& pm) {
  auto c = reg.create("taylor_adaptive");
  testing::MemoryChannels ch;
  ControllerContext ctx;
  ctx.name = "ctl";
  ctx.plant = &plant;
  ctx.params = &pm;
  ctx.channels = &ch;
  ctx.dt = ctx.period = 1e-3;
  c->init(ctx);
  return c;
}

TEST(RegressorRegistry, AModelBelongsToTheRegistryItWasAddedTo) {
  auto models = RegressorRegistry::with_builtin_models();
  models->add("half_inertia_link", [](const ParamMap&) { return std::make_unique<HalfInertiaLink>(); });
  ControllerRegistry with, without;
  register_manipulator_controllers(with, models);
  register_builtin_controllers(without);
  auto plant = testing::make_model("single_link", {}, "link");
  const ParamMap pm = testing::make_params(
      "controller", {{"model", "half_inertia_link"}, {"Kv", "10"}, {"Lambda", "10"}, {"T", "0.001"}});
  EXPECT_NO_THROW(init_taylor(with, *plant, pm));
  try {
    init_taylor(without, *plant, pm);
    FAIL() << "the model leaked into another registry";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.xml:2"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown regressor model 'half_inertia_link' (known: single_link, two_link_payload)"),
              std::string::npos)
        << what;
  }
  EXPECT_FALSE(RegressorRegistry::with_builtin_models()->has("half_inertia_link"));
  EXPECT_TRUE(models->has("half_inertia_link"));
}

}  // namespace
}  // namespace tvsim
