#include "engine/sim/build_world.h"

#include "engine/analytic/model.h"
#include "tvsim/error.h"
#include "engine/physics/bullet_world.h"
#include "engine/spec/spec.h"
#include "engine/sim/analytic_world.h"

namespace tvsim {

std::unique_ptr<World> build_world(const SceneSpec& spec) {
  if (spec.physics.plant == PlantKind::Analytic) {
    if (!spec.analytic)
      throw InputError(spec.physics.loc, "physics", "plant=\"analytic\" needs an <analytic model=...> element");
    const AnalyticSpec& a = *spec.analytic;
    const auto& models = analytic_models();
    auto it = models.find(a.model);
    if (it == models.end()) {
      std::string known;
      for (const auto& [k, f] : models) known += (known.empty() ? "" : ", ") + k;
      throw InputError(a.loc, "analytic", "unknown model '" + a.model + "' (known: " + known + ")");
    }
    AnalyticSpec declared = a;  // the scene's values, checked against the model's declarations
    auto decls = analytic_model_params().find(a.model);
    if (decls != analytic_model_params().end()) declared.params.declare(decls->second);
    auto model = it->second(declared, spec);
    declared.params.reject_unread();
    return std::make_unique<AnalyticWorld>(std::move(model));
  }
  return make_bullet_world(spec);
}

}  // namespace tvsim
