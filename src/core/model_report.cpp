#include "sddt/model_report.hpp"

#include <nlohmann/json.hpp>

namespace sddt {
namespace {

nlohmann::ordered_json Triple(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

}  // namespace

std::string ModelInfoJson(const Model& model) {
  nlohmann::ordered_json j;
  const InnArchitecture& a = model.architecture;
  j["architecture"] = {{"blocks", a.blocks},         {"width", a.width},
                       {"depth", a.depth},           {"fourier_frequencies", a.fourier_frequencies},
                       {"clamp", a.clamp},           {"activation", ToString(a.activation)},
                       {"description", a.Describe()}};
  j["parameter_count"] = model.parameters.size();
  const BaseSystemParams& b = model.base;
  j["base"] = {{"mu", b.mu},
               {"alpha", b.alpha},
               {"radius", b.radius},
               {"centre", {b.centre.x(), b.centre.y()}},
               {"angular_speed", b.angular_speed},
               {"direction", b.direction},
               {"period", b.Period()}};
  j["normalisation"] = {
      {"centre", {model.normalisation.centre.x(), model.normalisation.centre.y()}},
      {"scale", model.normalisation.scale}};
  nlohmann::ordered_json T = nlohmann::ordered_json::array();
  const Eigen::Matrix4d& M = model.X_WS.matrix();
  for (int r = 0; r < 4; ++r) T.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  j["T_world_surface"] = T;
  if (!model.provenance_json.empty()) {
    j["provenance"] = nlohmann::ordered_json::parse(model.provenance_json);
  }
  return j.dump();
}

std::string FloquetJson(const FloquetReport& floquet) {
  const nlohmann::ordered_json j = {{"period", floquet.period},
                                    {"numerical", Triple(floquet.numerical)},
                                    {"analytic", Triple(floquet.analytic)},
                                    {"numerical_exponents", Triple(floquet.numerical_exponents)},
                                    {"analytic_exponents", Triple(floquet.analytic_exponents)},
                                    {"max_abs_error", floquet.max_abs_error},
                                    {"max_exponent_error", floquet.max_exponent_error},
                                    {"closure_error", floquet.closure_error},
                                    {"tolerance", floquet.tolerance},
                                    {"exponent_tolerance", floquet.exponent_tolerance},
                                    {"consistent", floquet.consistent}};
  return j.dump();
}

}  // namespace sddt
