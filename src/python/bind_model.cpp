// sddt.Model, sddt.Policy and sddt.rollout: the learned system, batched over numpy arrays with the
// GIL released.
#include <algorithm>
#include <memory>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/floquet.hpp"
#include "sddt/inn.hpp"
#include "sddt/model.hpp"
#include "sddt/model_report.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace sddt::python {
namespace {

// What `sddt eval --json` prints.
py::object Evaluate(const Model& model, const py::object& sketch_value, double tolerance) {
  const SketchArgument sketch = ToSketchArgument(sketch_value);
  VerdictOptions verdict_options;
  verdict_options.max_hausdorff_normalised = tolerance;
  std::string why;
  if (!verdict_options.IsValid(&why)) throw InputError("tolerance: " + why);
  AdmissibilityReport report;
  CycleEvaluation e;
  Verdict verdict;
  {
    py::gil_scoped_release release;
    // The same clean-up as fit (closing a small gap, dropping duplicates) when it applies.
    report = CheckAdmissibility(sketch.input.points, {}, sketch.input.stroke_starts);
    e = EvaluateCycle(model, report.admissible ? report.cleaned : sketch.input.points);
    verdict = JudgeCycle(e, verdict_options);
  }
  return JsonToPython(EvaluationJson(e, verdict, report.admissible));
}

bool WorldFrame(const std::string& frame) {
  if (frame != "surface" && frame != "world")
    throw InputError("frame: expected 'surface' or 'world', got '" + frame + "'");
  return frame == "world";
}

// Points of the surface frame from points in `frame`, and velocities back.
Eigen::Matrix3Xd ToSurface(const Model& model, const Eigen::Matrix3Xd& p, bool world) {
  if (!world) return p;
  return model.X_WS.inverse() * p;  // Isometry times points: rotation and translation
}

struct PyPolicy {
  std::shared_ptr<const Policy> policy;
};

py::array_t<double> Velocity(const PyPolicy& self, const py::object& points,
                             const std::string& frame) {
  const bool world = WorldFrame(frame);
  const Eigen::Matrix3Xd p = PointsArgument(points, "points", 3, 0);
  Eigen::Matrix3Xd v;
  {
    py::gil_scoped_release release;
    const Model& model = self.policy->model();
    // The network's batched passes run on the policy's threads (get_threads() when it was made).
    v = self.policy->Velocity(ToSurface(model, p, world));
    if (world) v = model.X_WS.linear() * v;
  }
  return RowsArray(v);
}

py::array_t<double> VelocityJacobian(const PyPolicy& self, const py::object& points,
                                     const std::string& frame) {
  const bool world = WorldFrame(frame);
  const Eigen::Matrix3Xd p = PointsArgument(points, "points", 3, 0);
  py::array_t<double> out({static_cast<py::ssize_t>(p.cols()), py::ssize_t{3}, py::ssize_t{3}});
  double* data = out.mutable_data();
  Eigen::Index bad = -1;
  {
    py::gil_scoped_release release;
    const Policy& policy = *self.policy;
    PolicyWorkspace ws = policy.MakeWorkspace();
    for (Eigen::Index k = 0; k < p.cols(); ++k) {
      Eigen::Matrix3d J;
      if (world) {
        policy.VelocityWorld(p.col(k), ws, &J);
      } else {
        policy.Velocity(p.col(k), ws, &J);
      }
      if (!J.allFinite() && bad < 0) bad = k;
      // Row-major (3, 3) per point: J[k, i, j] = dv_i / dp_j.
      for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) data[9 * k + 3 * i + c] = J(i, c);
    }
  }
  if (bad >= 0) {
    throw Error("points[" + std::to_string(bad) +
                "]: the policy's velocity Jacobian is not finite there (the model's weights "
                "overflow)");
  }
  return out;
}

py::tuple RolloutArrays(const PyPolicy& self, const py::object& starts, double duration,
                        double dt, const std::string& method, bool world) {
  RolloutOptions options;
  options.duration = duration;
  options.dt = dt;
  options.method = RolloutMethodFromString(method);
  options.world = world;
  std::string why;
  if (!options.IsValid(&why)) throw InputError("rollout: " + why);
  const Eigen::Matrix3Xd x0 = PointsArgument(starts, "starts", 3);
  std::vector<Trajectory> trajectories;
  {
    py::gil_scoped_release release;
    trajectories = Rollout(*self.policy, x0, options);
  }
  const Eigen::Index samples = trajectories.front().t.size();
  py::array_t<double> x({static_cast<py::ssize_t>(trajectories.size()),
                         static_cast<py::ssize_t>(samples), py::ssize_t{3}});
  double* data = x.mutable_data();
  for (const Trajectory& trajectory : trajectories) {
    // Every trajectory is sampled on the same grid (sddt/rollout.hpp).
    std::copy(trajectory.x.data(), trajectory.x.data() + 3 * samples, data);
    data += 3 * samples;
  }
  const Eigen::VectorXd& t = trajectories.front().t;
  return py::make_tuple(py::array_t<double>(t.size(), t.data()), x);
}

PyPolicy MakePolicy(const Model& model) {
  py::gil_scoped_release release;
  return PyPolicy{std::make_shared<const Policy>(model)};
}

}  // namespace

void RegisterModel(py::module_& m) {
  py::class_<Model>(m, "Model", R"(A learned policy's complete description (the model file of `sddt fit`).

Make one with sddt.fit, Model.load or Model.identity; query it through sddt.Policy.)")
      .def_static(
          "load",
          [](const py::object& path) {
            const std::string p = PathArgument(path);
            py::gil_scoped_release release;
            return LoadModel(p);
          },
          py::arg("path"),
          "Reads and validates a model file; sddt.InputError names the file and the field.")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& name) {
            return ModelFromJsonString(text, name);
          },
          py::arg("text"), py::arg("name") = "<string>", "A model from the text of a model file.")
      .def_static(
          "identity",
          [](double radius, const py::object& centre) {
            const Eigen::MatrixXd c = PointsArgument(
                py::module_::import("numpy").attr("reshape")(centre, py::make_tuple(1, 2)),
                "centre", 2);
            return Model::Identity(radius, c.col(0));
          },
          py::arg("radius"), py::arg("centre") = py::make_tuple(0.0, 0.0),
          "The base system (identity network): a circle of this radius about centre.")
      .def(
          "save",
          [](const Model& model, const py::object& path) {
            const std::string p = PathArgument(path);
            py::gil_scoped_release release;
            SaveModel(model, p);
          },
          py::arg("path"), "Writes the model file (through a temporary file renamed into place).")
      .def("to_json", &ModelToJsonString, "The text of the model file.")
      .def(
          "cycle",
          [](const Model& model, int n) {
            if (n < 3 || n > 10000000)
              throw InputError("n: expected 3 to 10000000 samples, got " + std::to_string(n));
            Eigen::Matrix2Xd cycle;
            {
              py::gil_scoped_release release;
              cycle = Policy(model).LimitCycle(n);
            }
            return RowsArray(cycle);
          },
          py::arg("n") = 512,
          "The learned limit cycle at n equal phases of the base cycle: an (n, 2) array in "
          "sketch units (as `sddt cycle`).")
      .def("info", [](const Model& model) { return JsonToPython(ModelInfoJson(model)); },
           "Architecture, parameter count, base system, normalisation, T_world_surface and "
           "provenance: the dict of `sddt info --json` without its \"floquet\".")
      .def(
          "floquet",
          [](const Model& model, double tolerance) {
            FloquetReport report;
            {
              py::gil_scoped_release release;
              report = ComputeFloquet(Policy(model), tolerance);
            }
            return JsonToPython(FloquetJson(report));
          },
          py::arg("tolerance") = 1e-4,
          "The stability certificate: Floquet multipliers of the learned cycle, numerical and "
          "analytic, and whether they agree (\"consistent\"); `sddt info --json`'s \"floquet\".")
      .def("evaluate", &Evaluate, py::arg("sketch"), py::kw_only(), py::arg("tolerance") = 0.01,
           "The exact Hausdorff distance of the learned cycle to a sketch, its witnesses, "
           "length ratio, conditioning and verdict: the dict of `sddt eval --json`.")
      .def_property_readonly(
          "parameters",
          [](const Model& model) {
            py::array_t<double> p(model.parameters.size(), model.parameters.data());
            p.attr("setflags")(py::arg("write") = false);
            return p;
          },
          "The network's parameters (a read-only copy).")
      .def_property_readonly("X_WS", [](const Model& model) { return PoseArray(model.X_WS); },
                             "(4, 4) pose of the surface frame in the world.")
      .def_property_readonly("architecture",
                             [](const Model& model) { return model.architecture.Describe(); })
      .def_property_readonly("period", [](const Model& model) { return model.base.Period(); })
      .def("__repr__", [](const Model& model) {
        return "<sddt.Model " + model.architecture.Describe() + ">";
      });

  py::class_<PyPolicy>(m, "Policy", R"(The learned policy f(x) = J_F(F^-1(x)) g(F^-1(x)) of a model.

Immutable and safe to share between threads; each call releases the GIL.)")
      .def(py::init(&MakePolicy), py::arg("model"),
           "Checks the model (its learned cycle must be usable) and prepares its network.")
      .def("velocity", &Velocity, py::arg("points"), py::kw_only(), py::arg("frame") = "surface",
           R"(Velocities at many points in one call.

Args:
    points: (N, 3) positions, in the surface frame (sketch units; the surface is y = 0) or,
        with frame="world", in the world through the model's X_WS.
    frame: "surface" or "world".

Returns:
    (N, 3) velocities in the same frame.)")
      .def("velocity_jacobian", &VelocityJacobian, py::arg("points"), py::kw_only(),
           py::arg("frame") = "surface",
           "The exact (analytic) Jacobians dv/dp at (N, 3) points: an (N, 3, 3) array with "
           "J[k, i, j] = dv_i / dp_j at point k.")
      .def_property_readonly("model", [](const PyPolicy& self) { return self.policy->model(); })
      .def_property_readonly("period", [](const PyPolicy& self) { return self.policy->Period(); });

  m.def(
      "rollout",
      [](const py::object& model_or_policy, const py::object& starts, double duration, double dt,
         const std::string& method, const std::string& frame) {
        const PyPolicy policy = py::isinstance<PyPolicy>(model_or_policy)
                                    ? model_or_policy.cast<PyPolicy>()
                                    : MakePolicy(model_or_policy.cast<Model>());
        return RolloutArrays(policy, starts, duration, dt, method, WorldFrame(frame));
      },
      py::arg("model"), py::arg("starts"), py::arg("duration"), py::arg("dt") = 0.01,
      py::kw_only(), py::arg("method") = "exact", py::arg("frame") = "surface",
      R"(Trajectories of the learned system from many starts (as `sddt rollout`).

Args:
    model: a Model or a Policy.
    starts: (S, 3) start positions (surface frame, or world with frame="world").
    duration: total time (> 0); samples at t_k = min(k dt, duration).
    dt: sample spacing (and RK4's step).
    method: "exact" (the closed-form flow F(phi_t(F^-1(x0))), the default), "rk4" or "dopri5".
    frame: "surface" or "world".

Returns:
    (t, x): t an (K,) array of sample times, x an (S, K, 3) array of states.)");
}

}  // namespace sddt::python
