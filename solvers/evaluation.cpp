// The evaluations shared by every method: the learned cycle against the sketch (exact H, length,
// conditioning, the verdict) and the contact evaluation by rollout (the paper's Table 1 protocol).
#include "sddt/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sddt/base_system.hpp"
#include "sddt/error.hpp"
#include "sddt/inn.hpp"
#include "sddt/policy.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

using RolloutFunction =
    std::function<std::vector<Trajectory>(const Eigen::Matrix3Xd&, const RolloutOptions&)>;

ContactEvaluation EvaluateContactImpl(const RolloutFunction& rollout, double period,
                                      const Eigen::Matrix2Xd& sketch,
                                      const ContactEvaluationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("contact evaluation options: " + why);
  if (sketch.cols() < 3 || !sketch.allFinite())
    throw InputError("contact evaluation: the sketch needs at least 3 finite points");
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError("contact evaluation: the period must be > 0");
  const double scale = NormaliseSketch(sketch).scale;
  const double threshold = options.contact_threshold * scale;

  RolloutOptions ro;
  ro.duration = options.periods * period;
  ro.dt = period / options.samples_per_period;
  ro.method = options.method;
  ro.abs_tol = options.abs_tol * scale;
  ro.rel_tol = options.rel_tol;

  ContactEvaluation e;
  e.bbox_diagonal = BoundingBoxDiagonal(sketch);
  const Eigen::Matrix3Xd starts = ContactEvaluationStarts(sketch);
  std::vector<Eigen::Vector2d> all;
  std::ostringstream notes;
  for (Eigen::Index j = 0; j < starts.cols(); ++j) {
    std::vector<Trajectory> trajectory;
    try {
      trajectory = rollout(starts.col(j), ro);
    } catch (const Error& error) {
      notes << "start " << j + 1 << ": " << error.what() << "; ";
      continue;
    }
    const Eigen::Matrix3Xd& x = trajectory.front().x;
    std::vector<Eigen::Vector2d> mine;
    for (Eigen::Index k = 0; k < x.cols(); ++k)
      if (std::abs(x(1, k)) < threshold) mine.emplace_back(x(0, k), x(2, k));
    if (mine.empty()) {
      notes << "start " << j + 1 << ": no sample in contact; ";
      continue;
    }
    Eigen::Matrix2Xd points(2, static_cast<Eigen::Index>(mine.size()));
    for (std::size_t i = 0; i < mine.size(); ++i)
      points.col(static_cast<Eigen::Index>(i)) = mine[i];
    e.per_start_normalised[j] = HausdorffPointsToPolyline(points, sketch).value / e.bbox_diagonal;
    all.insert(all.end(), mine.begin(), mine.end());
  }
  e.message = notes.str();
  if (all.empty()) {
    e.ok = false;
    if (e.message.empty()) e.message = "no contact points";
    return e;
  }
  e.points.resize(2, static_cast<Eigen::Index>(all.size()));
  for (std::size_t i = 0; i < all.size(); ++i) e.points.col(static_cast<Eigen::Index>(i)) = all[i];
  e.contact_points = static_cast<int>(all.size());
  e.hausdorff = HausdorffPointsToPolyline(e.points, sketch).value;
  e.hausdorff_normalised = e.hausdorff / e.bbox_diagonal;
  e.ok = e.message.empty();
  return e;
}

}  // namespace

bool ContactEvaluationOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(periods > 0.0) || !std::isfinite(periods)) return fail("periods must be > 0");
  if (samples_per_period < 16) return fail("samples_per_period must be >= 16");
  if (!(contact_threshold > 0.0)) return fail("contact_threshold must be > 0");
  if (!(abs_tol > 0.0) || !(rel_tol > 0.0)) return fail("tolerances must be > 0");
  return true;
}

Eigen::Matrix3Xd ContactEvaluationStarts(const Eigen::Matrix2Xd& sketch) {
  const Eigen::Vector2d lo = sketch.rowwise().minCoeff(), hi = sketch.rowwise().maxCoeff();
  const Eigen::Vector2d size = hi - lo;
  const double d = size.norm();
  const Eigen::Vector2d c = Centroid(sketch);
  Eigen::Matrix3Xd starts(3, 3);
  starts.col(0) << c.x() + 0.1 * size.x(), 0.5 * d, c.y() + 0.1 * size.y();
  starts.col(1) << hi.x() + 0.25 * size.x(), 0.25 * d, c.y();
  starts.col(2) << lo.x() - 0.25 * size.x(), 0.75 * d, lo.y() - 0.25 * size.y();
  return starts;
}

ContactEvaluation EvaluateContact(const VectorField& field, double period,
                                  const Eigen::Matrix2Xd& sketch,
                                  const ContactEvaluationOptions& options) {
  // No model, no closed form: the exact default integrates with Dormand-Prince.
  ContactEvaluationOptions integrated = options;
  if (integrated.method == RolloutOptions::Method::kExact) {
    integrated.method = RolloutOptions::Method::kDopri5;
  }
  return EvaluateContactImpl(
      [&field](const Eigen::Matrix3Xd& starts, const RolloutOptions& ro) {
        return Rollout(field, starts, ro);
      },
      period, sketch, integrated);
}

ContactEvaluation EvaluateContact(const Model& model, const Eigen::Matrix2Xd& sketch,
                                  const ContactEvaluationOptions& options) {
  const Policy policy(model);
  return EvaluateContactImpl(
      [&policy](const Eigen::Matrix3Xd& starts, const RolloutOptions& ro) {
        return Rollout(policy, starts, ro);
      },
      policy.Period(), sketch, options);
}

double TrajectoryHausdorff(const VectorField& field, double period, const Eigen::Vector2d& start,
                           const Eigen::Matrix2Xd& sketch, double first_period, double last_period,
                           int samples_per_period) {
  if (!(last_period > first_period) || first_period < 0.0 || samples_per_period < 16)
    throw InputError("TrajectoryHausdorff: need 0 <= first_period < last_period");
  const double scale = NormaliseSketch(sketch).scale;
  RolloutOptions ro;
  ro.duration = last_period * period;
  ro.dt = period / samples_per_period;
  ro.method = RolloutOptions::Method::kDopri5;
  ro.abs_tol = 1e-8 * scale;
  ro.rel_tol = 1e-8;
  Eigen::Matrix3Xd x0(3, 1);
  x0 << start.x(), 0.0, start.y();
  std::vector<Trajectory> trajectory;
  try {
    trajectory = Rollout(field, x0, ro);
  } catch (const Error&) {
    return -1.0;
  }
  const Trajectory& t = trajectory.front();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < t.t.size(); ++k)
    if (t.t[k] >= first_period * period - 1e-12) keep.push_back(k);
  Eigen::Matrix2Xd points(2, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) {
    points.col(static_cast<Eigen::Index>(i)) << t.x(0, keep[i]), t.x(2, keep[i]);
  }
  return HausdorffPointsToPolyline(points, sketch).value;
}

CycleEvaluation EvaluateCycle(const Model& model, const Eigen::Matrix2Xd& sketch,
                              double tolerance) {
  if (sketch.cols() < 2 || !sketch.allFinite()) {
    throw InputError("eval: the sketch needs at least 2 finite points");
  }
  CycleEvaluation e;
  e.bbox_diagonal = BoundingBoxDiagonal(sketch);
  if (tolerance <= 0.0) tolerance = 1e-6 * e.bbox_diagonal;
  CouplingInn inn(model.architecture);
  inn.set_parameters(model.parameters);
  // A polyline within a quarter of the tolerance of the learned cycle (adaptively bisected where
  // the cycle bends), the polyline-to-polyline distance exact to another quarter, and a sketch of
  // more than kDenseSketchVertices simplified to within a third quarter (so that the cost follows
  // the sketch's detail, not its point count).
  const double scale = model.normalisation.scale > 0 ? model.normalisation.scale : 1.0;
  Eigen::Matrix2Xd cycle = SampleImageOfCircle(inn, model.base.centre, model.base.radius,
                                               0.25 * tolerance / scale);
  cycle = FromNormalised(model.normalisation, cycle);
  const HausdorffResult previous = HausdorffPolylines(
      sketch.cols() > kDenseSketchVertices ? SimplifyClosedPolyline(sketch, 0.25 * tolerance)
                                           : sketch,
      cycle, 0.25 * tolerance);
  e.cycle_samples = static_cast<int>(cycle.cols());
  e.hausdorff = previous.value;
  e.sketch_to_cycle = previous.a_to_b;
  e.cycle_to_sketch = previous.b_to_a;
  e.hausdorff_normalised = e.bbox_diagonal > 0 ? e.hausdorff / e.bbox_diagonal : 0.0;
  // witness_a lies on the sketch and witness_b on the cycle.
  e.witness_sketch = previous.witness_a;
  e.witness_cycle = previous.witness_b;
  e.cycle_length = Perimeter(cycle);
  e.sketch_length = Perimeter(ResampleByArcLength(sketch, CycleEvaluation::kLengthSamples));
  e.length_ratio = e.sketch_length > 0.0 ? e.cycle_length / e.sketch_length : 0.0;
  // Singular values of each 2x2 J_F on the base cycle.
  Jacobians2 J;
  inn.Forward(BaseSystem(model.base).SampleCycle(CycleEvaluation::kConditionSamples), &J);
  e.max_condition = 0.0;
  for (Eigen::Index k = 0; k < J.cols(); ++k) {
    const Eigen::Matrix2d Jk = Eigen::Map<const Eigen::Matrix2d>(J.col(k).data());
    const Eigen::Vector2d sv = Jk.jacobiSvd().singularValues();
    const double condition = sv[1] > 0.0 ? sv[0] / sv[1] : std::numeric_limits<double>::infinity();
    e.max_condition = std::max(e.max_condition, condition);
  }
  return e;
}

bool VerdictOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(max_hausdorff_normalised > 0.0) || !std::isfinite(max_hausdorff_normalised))
    return fail("the Hausdorff tolerance must be a positive fraction of the diagonal");
  if (!(max_length_error > 0.0) || !std::isfinite(max_length_error))
    return fail("the length tolerance must be positive");
  if (!(max_condition >= 1.0)) return fail("the condition-number bound must be >= 1");
  return true;
}

const char* ToString(FitVerdict verdict) { return verdict == FitVerdict::kGood ? "good" : "poor"; }

Verdict JudgeCycle(const CycleEvaluation& e, const VerdictOptions& options) {
  Verdict v;
  auto number = [](double x) {
    std::ostringstream out;
    out << std::setprecision(3) << x;
    return out.str();
  };
  if (!std::isfinite(e.hausdorff_normalised) ||
      e.hausdorff_normalised > options.max_hausdorff_normalised) {
    v.reasons.push_back("H = " + number(e.hausdorff_normalised) +
                        " of the bounding-box diagonal is above the tolerance " +
                        number(options.max_hausdorff_normalised));
  }
  if (!std::isfinite(e.length_ratio) || std::abs(e.length_ratio - 1.0) > options.max_length_error) {
    v.reasons.push_back("the cycle is " + number(e.length_ratio) +
                        " times as long as the sketch (allowed: within " +
                        number(100.0 * options.max_length_error) +
                        " %): it " + (e.length_ratio > 1.0 ? "zig-zags or folds" : "cuts corners"));
  }
  if (!std::isfinite(e.max_condition) || e.max_condition > options.max_condition) {
    v.reasons.push_back("J_F's condition number along the cycle reaches " +
                        number(e.max_condition) + " (bound " + number(options.max_condition) +
                        "): F folds the cycle");
  }
  v.verdict = v.reasons.empty() ? FitVerdict::kGood : FitVerdict::kPoor;
  return v;
}

}  // namespace sddt

namespace sddt {

std::string EvaluationJson(const CycleEvaluation& e, const Verdict& verdict,
                           bool sketch_admissible) {
  nlohmann::json j;
  j["hausdorff"] = e.hausdorff;
  j["hausdorff_normalised"] = e.hausdorff_normalised;
  j["sketch_to_cycle"] = e.sketch_to_cycle;
  j["cycle_to_sketch"] = e.cycle_to_sketch;
  j["witness_sketch"] = {e.witness_sketch.x(), e.witness_sketch.y()};
  j["witness_cycle"] = {e.witness_cycle.x(), e.witness_cycle.y()};
  j["bbox_diagonal"] = e.bbox_diagonal;
  j["cycle_samples"] = e.cycle_samples;
  j["sketch_admissible"] = sketch_admissible;
  j["cycle_length"] = e.cycle_length;
  j["sketch_length"] = e.sketch_length;
  j["length_ratio"] = e.length_ratio;
  j["max_condition"] = e.max_condition;
  j["verdict"] = ToString(verdict.verdict);
  j["verdict_reasons"] = verdict.reasons;
  return j.dump();
}

}  // namespace sddt
