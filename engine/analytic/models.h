// Factories of the analytic models (one per model file); registry.cc lists them by name.
#pragma once

#include <memory>

#include "engine/analytic/model.h"

namespace tvsim {

std::unique_ptr<AnalyticModel> make_two_link_model(const AnalyticSpec& spec, const SceneSpec& scene);     // two_link.cc
std::unique_ptr<AnalyticModel> make_single_link_model(const AnalyticSpec& spec, const SceneSpec& scene);  // single_link.cc
std::unique_ptr<AnalyticModel> make_rigid_body_model(const AnalyticSpec& spec, const SceneSpec& scene);  // rigid_body.cc
std::unique_ptr<AnalyticModel> make_pouring_arm_model(const AnalyticSpec& spec, const SceneSpec& scene);  // pouring_arm.cc
std::unique_ptr<AnalyticModel> make_spacecraft_paper_model(const AnalyticSpec& spec, const SceneSpec& scene);  // spacecraft_paper.cc

// Their parameter declarations (each in the model's file).
ParamDecls two_link_params();
ParamDecls single_link_params();
ParamDecls rigid_body_params();
ParamDecls pouring_arm_params();
ParamDecls spacecraft_paper_params();

}  // namespace tvsim
