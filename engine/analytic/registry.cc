// The analytic models tvsim ships. Each model's file provides a factory; add a line here.
#include "engine/analytic/model.h"
#include "engine/analytic/models.h"

namespace tvsim {

const std::map<std::string, AnalyticFactory>& analytic_models() {
  static const std::map<std::string, AnalyticFactory> models = {
      {"two_link", make_two_link_model},
      {"single_link", make_single_link_model},
      {"rigid_body", make_rigid_body_model},
      {"spacecraft_paper", make_spacecraft_paper_model},
      {"pouring_arm", make_pouring_arm_model},
  };
  return models;
}

const std::map<std::string, std::shared_ptr<const ParamDecls>>& analytic_model_params() {
  static const std::map<std::string, std::shared_ptr<const ParamDecls>> params = {
      {"two_link", std::make_shared<const ParamDecls>(two_link_params())},
      {"single_link", std::make_shared<const ParamDecls>(single_link_params())},
      {"rigid_body", std::make_shared<const ParamDecls>(rigid_body_params())},
      {"spacecraft_paper", std::make_shared<const ParamDecls>(spacecraft_paper_params())},
      {"pouring_arm", std::make_shared<const ParamDecls>(pouring_arm_params())},
  };
  return params;
}

}  // namespace tvsim
