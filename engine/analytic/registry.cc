// The analytic models tvsim ships. Each model's file provides a factory; add a line here.
#include "engine/analytic/model.h"
#include "engine/analytic/models.h"

namespace tvsim {

const std::map<std::string, AnalyticFactory>& analytic_models() {
  static const std::map<std::string, AnalyticFactory> models = {
      // {"two_link", make_two_link_model},
  };
  return models;
}

}  // namespace tvsim
