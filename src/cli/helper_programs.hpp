#pragma once
// The subcommands `sddt` runs in helper programs installed beside it (`sddt-bench`, `sddt-viz`,
// `sddt-robot`). The figures and the sketch window load Qt through OpenCV's highgui, the arms
// KDL, urdfdom and ROS's console: about 0.05 s of start-up, half of `validate`'s time, that fit,
// validate and eval would otherwise pay. One description serves the listing of `sddt --help`
// and the helper's own subcommand.
#include <string>
#include <vector>

namespace sddt::cli {

struct HelperCommand {
  const char* name;
  const char* program;  // beside `sddt`
  const char* description;
};

inline constexpr HelperCommand kHelperCommands[] = {
    {"bench", "sddt-bench", "Fit and evaluate every (shape, solver, seed) of a silhouette dataset"},
    {"bench-merge", "sddt-bench",
     "Join the CSVs of sharded sddt bench runs and rewrite the summary"},
    {"execute", "sddt-robot",
     "Drive a kinematic arm with the policy: the tool on the learned cycle, normal to the "
     "surface, inside the joint limits"},
    {"gallery", "sddt-viz",
     "Tile the cycles figures of several (model, sketch) pairs into one PNG"},
    {"overlay", "sddt-viz",
     "Draw the learned cycle and a rollout into the camera image of a scene"},
    {"plot", "sddt-viz", "Render the paper's figures of a model as a PNG"},
    {"sketch", "sddt-viz",
     "Interactive window: draw a closed stroke on the camera image and fit it"},
};

// The entry of kHelperCommands named `name`, or nullptr.
const HelperCommand* FindHelperCommand(const std::string& name);

// The description of a helper's subcommand (throws std::logic_error for a name not above).
std::string HelperDescription(const std::string& name);

// Replaces this process by `program` (looked up beside the running one) with argv
// ["sddt", subcommand, args...]; throws sddt::Error when it cannot.
[[noreturn]] void RunHelperProgram(const std::string& program, const std::string& subcommand,
                                   const std::vector<std::string>& args);

}  // namespace sddt::cli
