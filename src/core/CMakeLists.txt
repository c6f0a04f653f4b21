# sddt::core: the INN, base and learned systems, the policy, model files, rollouts, Floquet.
# What a robot controller links: Eigen, Boost.Odeint (header-only) and nlohmann-json only.
sddt_add_library(core SOURCES
  atomic_file.cpp base_system.cpp floquet.cpp inn.cpp model_io.cpp policy.cpp rollout.cpp)
target_link_libraries(sddt_core
  PUBLIC Eigen3::Eigen
  PRIVATE Boost::boost nlohmann_json::nlohmann_json)
