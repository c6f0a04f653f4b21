# sddt::fit: the Hausdorff problem, the staged driver (Fit), the evaluations and the baselines.
# Each backend is a static component of its own folder that only translates one stage's problem
# for its solver; the optional ones are left out with SDDT_WITH_IPOPT / SDDT_WITH_NLOPT.
sddt_add_library(fit SOURCES
  fit.cpp staged_driver.cpp hausdorff_problem.cpp epigraph.cpp minimax_finish.cpp evaluation.cpp
  simplex_qp_active_set.cpp baselines/baselines.cpp)
target_link_libraries(sddt_fit PUBLIC sddt_geometry sddt_core PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(sddt_fit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The problem's internal headers (backend.hpp, hausdorff_problem.hpp, epigraph.hpp, minimax_finish.hpp), for the
# backends, the tests and the kernel benchmarks of this tree; never installed.
add_library(sddt_fit_internal INTERFACE)
target_include_directories(sddt_fit_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/include/fit)
target_link_libraries(sddt_fit_internal INTERFACE sddt_geometry sddt_core)

sddt_add_component(sddt_fit_adam SOURCES adam/adam_backend.cpp)
target_link_libraries(sddt_fit_adam PRIVATE sddt_fit_internal)
target_link_libraries(sddt_fit PRIVATE sddt_fit_adam)

if(SDDT_WITH_NLOPT)
  # With MinimizeDerivativeFree (nlopt/derivative_free.hpp), the base-circle baseline's search.
  sddt_add_component(sddt_fit_nlopt SOURCES nlopt/nlopt_backend.cpp nlopt/derivative_free.cpp
                     nlopt/simplex_qp_nlopt.cpp)
  target_link_libraries(sddt_fit_nlopt PRIVATE sddt_fit_internal NLopt::nlopt)
  sddt_add_component(sddt_fit_smooth SOURCES smooth/lbfgs_smooth.cpp)
  target_link_libraries(sddt_fit_smooth PRIVATE sddt_fit_internal NLopt::nlopt)
  # NLopt itself comes with the components (link only): no sddt_fit source includes it.
  target_link_libraries(sddt_fit PRIVATE sddt_fit_nlopt sddt_fit_smooth)
  target_compile_definitions(sddt_fit PRIVATE SDDT_WITH_NLOPT=1)
endif()
if(SDDT_WITH_IPOPT)
  sddt_add_component(sddt_fit_ipopt SOURCES ipopt/ipopt_backend.cpp ipopt/simplex_qp_ipopt.cpp)
  target_link_libraries(sddt_fit_ipopt PRIVATE sddt_fit_internal PkgConfig::IPOPT)
  target_link_libraries(sddt_fit PRIVATE sddt_fit_ipopt)
  target_compile_definitions(sddt_fit PRIVATE SDDT_WITH_IPOPT=1)
endif()
