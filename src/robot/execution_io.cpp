// The execution's files: JSON shaped like trajectory_msgs/JointTrajectory (plus the tool path and
// the report) and CSV.
#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sddt/execute.hpp"

namespace sddt {
namespace {

// -1 (not measured) and non-finite values are written as null.
nlohmann::json Number(double value) {
  if (!std::isfinite(value) || value == -1.0) return nullptr;
  return value;
}

}  // namespace

std::string ReportToJson(const ExecutionReport& r) {
  nlohmann::json j;
  j["status"] = r.status == ExecutionReport::Status::kCompleted ? "completed" : "not run";
  j["message"] = r.message;
  j["steps"] = r.steps;
  j["dt_s"] = Number(r.dt_s);
  j["speed_scale"] = Number(r.speed_scale);
  j["mean_cycle_speed_m_per_s"] = Number(r.mean_cycle_speed_m_per_s);
  j["period_s"] = Number(r.period_s);
  j["time_to_contact_s"] = Number(r.time_to_contact_s);
  j["max_distance_to_cycle_m"] = Number(r.max_distance_to_cycle_m);
  j["hausdorff_to_cycle_m"] = Number(r.hausdorff_to_cycle_m);
  j["hausdorff_to_sketch_m"] = Number(r.hausdorff_to_sketch_m);
  j["last_period_max_distance_to_cycle_m"] = Number(r.last_period_max_distance_to_cycle_m);
  j["last_period_hausdorff_to_cycle_m"] = Number(r.last_period_hausdorff_to_cycle_m);
  j["max_orientation_error_deg"] = Number(r.max_orientation_error_deg);
  j["final_orientation_error_deg"] = Number(r.final_orientation_error_deg);
  j["min_position_margin"] = {{"value", Number(r.min_position_margin)},
                              {"joint", r.min_position_margin_joint}};
  j["min_velocity_margin"] = {{"fraction", Number(r.min_velocity_margin)},
                              {"joint", r.min_velocity_margin_joint}};
  j["min_acceleration_margin"] = {{"fraction", Number(r.min_acceleration_margin)},
                                  {"joint", r.min_acceleration_margin_joint}};
  j["min_manipulability"] = Number(r.min_manipulability);
  j["scaled_steps"] = r.scaled_steps;
  j["min_scale"] = Number(r.min_scale);
  j["braking_clamps"] = r.braking_clamps;
  j["push_displacement_m"] = Number(r.push_displacement_m);
  j["time_back_on_cycle_s"] = Number(r.time_back_on_cycle_s);
  return j.dump(2);
}

std::string ExecutionToJson(const ExecutionResult& result) {
  nlohmann::json j;
  j["joint_names"] = result.joint_names;
  nlohmann::json points = nlohmann::json::array();
  const Eigen::Index n = result.positions.rows();
  for (Eigen::Index k = 0; k < result.time_s.size(); ++k) {
    std::vector<double> q(static_cast<std::size_t>(n)), qd(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      q[static_cast<std::size_t>(i)] = result.positions(i, k);
      qd[static_cast<std::size_t>(i)] = result.velocities(i, k);
    }
    points.push_back({{"positions", q}, {"velocities", qd}, {"time_from_start", result.time_s[k]}});
  }
  j["points"] = std::move(points);
  nlohmann::json path = nlohmann::json::array();
  for (Eigen::Index k = 0; k < result.tool_path_W.cols(); ++k) {
    path.push_back({result.tool_path_W(0, k), result.tool_path_W(1, k), result.tool_path_W(2, k)});
  }
  j["tool_path"] = std::move(path);
  j["report"] = nlohmann::json::parse(ReportToJson(result.report));
  return j.dump() + "\n";
}

std::string ExecutionToCsv(const ExecutionResult& result) {
  std::ostringstream out;
  out << std::setprecision(17) << "time";
  const Eigen::Index n = result.positions.rows();
  for (Eigen::Index i = 1; i <= n; ++i) out << ",q" << i;
  for (Eigen::Index i = 1; i <= n; ++i) out << ",qd" << i;
  out << ",x,y,z\n";
  for (Eigen::Index k = 0; k < result.time_s.size(); ++k) {
    out << result.time_s[k];
    for (Eigen::Index i = 0; i < n; ++i) out << ',' << result.positions(i, k);
    for (Eigen::Index i = 0; i < n; ++i) out << ',' << result.velocities(i, k);
    out << ',' << result.tool_path_W(0, k) << ',' << result.tool_path_W(1, k) << ','
        << result.tool_path_W(2, k) << '\n';
  }
  return out.str();
}

}  // namespace sddt
