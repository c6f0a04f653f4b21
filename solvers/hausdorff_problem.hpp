#pragma once
// The fit as one problem that knows no solver (every backend in solvers/<name>/ only translates
// it). Everything is in the INN's normalised coordinates: the sketch has its centroid at the origin
// and mean radius 1, and the base cycle C is the unit circle.
//
// Variables x = [theta (P), phi (n, only with phase variables)]. Terms, each a squared distance:
//   k <  n: sketch -> cycle, |s_k - F(c(phi_k))|^2, c(phi) = (cos phi, sin phi)
//   k >= n: cycle -> sketch, dist^2(F(c_j), S) for m fixed base-cycle samples c_j, through the
//           sketch polyline's AABB-tree distance queries
// and the identity regulariser reg(theta) = mean_r |F(y_r) - y_r|^2 over samples y_r of the region
// of interest (the forward variant of the paper's |x - F^-1(x)|^2: both vanish exactly when F is
// the identity there, agree to first order near it, and the forward one reuses the batched
// forward/backward kernels).
// The epigraph program is: min t + alpha reg(theta) s.t. term_k(x) <= t for every k.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/inn.hpp"
#include "sddt/polyline_distance.hpp"

namespace sddt::solvers {

struct ProblemSetup {
  Eigen::Matrix2Xd sketch_samples;          // n points, normalised, in drawing order
  Eigen::VectorXd initial_phases;           // n: base-cycle phase of each sketch sample
  Eigen::Matrix2Xd sketch_polyline;         // the cleaned closed sketch, normalised
  int cycle_samples = 256;                  // m
  bool phase_variables = true;              // else phases are data, re-assigned by ReassignPhases
  Eigen::Matrix2Xd regularization_samples;  // may be empty
  double regularization = 0.0;              // alpha
};

class HausdorffProblem {
 public:
  HausdorffProblem(ProblemSetup setup, const InnArchitecture& architecture);

  int num_parameters() const { return inn_.num_parameters(); }
  int num_phases() const { return setup_.phase_variables ? num_sketch_terms() : 0; }
  int num_variables() const { return num_parameters() + num_phases(); }
  int num_sketch_terms() const { return static_cast<int>(setup_.sketch_samples.cols()); }
  int num_cycle_terms() const { return static_cast<int>(cycle_points_.cols()); }
  int num_terms() const { return num_sketch_terms() + num_cycle_terms(); }
  double regularization_weight() const { return setup_.regularization; }
  const ProblemSetup& setup() const { return setup_; }
  const InnArchitecture& architecture() const { return inn_.architecture(); }

  // theta = the given INN parameters, phases = the setup's initial phases.
  Eigen::VectorXd InitialVariables(const Eigen::VectorXd& theta) const;
  Eigen::VectorXd Theta(const Eigen::VectorXd& x) const { return x.head(num_parameters()); }
  // The phase of sketch term k (a variable or, without phase variables, data).
  double Phase(const Eigen::VectorXd& x, int k) const;

  // Every term's squared distance at x.
  void Terms(const Eigen::VectorXd& x, Eigen::VectorXd* sq) const;
  // f = sum_k w_k term_k(x) + alpha reg(theta), its gradient with respect to x, and the terms.
  double WeightedGradient(const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd* sq,
                          Eigen::VectorXd* grad) const;
  // The same with weights chosen from the terms in the same pass: weigh(sq, &w) returns the
  // objective's term part h(sq) and sets w = dh/dsq; f = h(sq) + alpha reg(theta).
  using Weighing = std::function<double(const Eigen::VectorXd& sq, Eigen::VectorXd* w)>;
  double WeightedGradient(const Eigen::VectorXd& x, const Weighing& weigh, Eigen::VectorXd* sq,
                          Eigen::VectorXd* grad) const;
  // The correspondence objective: f = mean_k |F(c(phi_k)) - target_k|^2 over the sketch terms
  // alone + alpha reg(theta), and its gradient with respect to theta only (size P: the phases are
  // held). Cheaper than WeightedGradient: no cycle terms, no distance queries.
  double CorrespondenceGradient(const Eigen::VectorXd& x, Eigen::VectorXd* sq,
                                Eigen::VectorXd* grad_theta) const;
  // For the listed terms: values, dense d term / d theta rows (|terms| x P, column-major) and
  // d term / d phi_k (0 for cycle terms and without phase variables).
  void TermJacobian(const Eigen::VectorXd& x, const std::vector<int>& terms, Eigen::VectorXd* sq,
                    Eigen::MatrixXd* d_theta, Eigen::VectorXd* d_phase) const;
  // alpha reg(theta) and its gradient with respect to theta (size P).
  double Regularization(const Eigen::VectorXd& x, Eigen::VectorXd* grad_theta) const;

  // Without phase variables: sets each sketch sample's phase to that of the nearest point of the
  // learned cycle sampled at `samples` phases. No-op with phase variables.
  void ReassignPhases(const Eigen::VectorXd& x, int samples = 2048);
  // Without phase variables: back to the setup's initial phases. No-op with phase variables.
  void ResetPhases() { fixed_phases_ = setup_.initial_phases; }

  // Exchange step for the semi-infinite cycle -> sketch constraint: finds the points of the whole
  // learned cycle (adaptively sampled) that lie farther from the targets than every cycle sample
  // does, and adds the phases of up to max_new of the worst local maxima as cycle samples, so
  // that excursions between the fixed samples become visible to the solver. Extra samples are
  // capped at the setup's m in total. Returns how many were added.
  int AddWorstCyclePoints(const Eigen::VectorXd& x, int max_new);

  // Re-places the setup's m base-cycle samples (dropping the exchange steps' extra ones) at equal
  // arc length along the learned cycle at x, sampled at 16 m equal phases, so that an arc of the
  // base cycle F stretches gets as many samples as its image's length asks. Keeps the samples as
  // they are when the cycle is not finite. Returns whether it re-placed them.
  bool RespaceCycleSamples(const Eigen::VectorXd& x);
  // The base-cycle points of the cycle terms (unit vectors), the setup's m then the extra ones.
  const Eigen::Matrix2Xd& cycle_points() const { return cycle_points_; }

  // Replaces the targets the terms measure against (n samples, same order, and the polyline the
  // cycle samples' distances are taken to), e.g. by a smoothed sketch for a coarse-to-fine start.
  // ExactHausdorff keeps measuring against the setup's sketch.
  void SetTargets(const Eigen::Matrix2Xd& samples, const Eigen::Matrix2Xd& polyline);
  const Eigen::Matrix2Xd& targets() const { return targets_; }

  // Whether F at x is invertible in double precision on `samples` equal phases of the base cycle
  // (sddt::CheckImages: the check a model file must pass when read); else why not.
  // Also false when a round trip F^-1(F(c)) is off by more than kRoundTripMargin (relative), 100
  // times inside CheckImages' bound, so that the result passes that check between the phases too.
  static constexpr double kRoundTripMargin = 1e-8;
  bool CycleIsInvertible(const Eigen::VectorXd& x, int samples, std::string* why) const;
  // The learned cycle F(C) at n equal phases (normalised units).
  Eigen::Matrix2Xd LearnedCycle(const Eigen::VectorXd& x, int n) const;
  // Exact Hausdorff distance (normalised units) between the learned cycle and the sketch polyline:
  // the cycle sampled adaptively until its chords are within `tolerance` of it (the value is
  // then within about that of the exact one).
  HausdorffResult ExactHausdorff(const Eigen::VectorXd& x, double tolerance = 1e-5) const;

 private:
  // Columns a batched pass gives the regulariser's samples (its last ones; 0 when it is off).
  int RegularizationColumns() const;
  // alpha reg(theta) from the last RegularizationColumns() images of a batched pass, its
  // cotangents written into the same columns of g.
  double RegularizationPart(const Eigen::Matrix2Xd& images, Eigen::Matrix2Xd* g) const;
  // Distances of cycle images to the sketch (and their closest points when `closest`), split
  // over the INN's threads: each query is independent, so any thread count gives the same bits.
  void CycleDistances(const Eigen::Ref<const Eigen::Matrix2Xd>& images, Eigen::VectorXd* distance,
                      Eigen::Matrix2Xd* closest) const;
  // Base-cycle points of the given terms at x.
  Eigen::Matrix2Xd BasePoints(const Eigen::VectorXd& x, const std::vector<int>* terms) const;
  void SetTheta(const Eigen::VectorXd& x) const;

  ProblemSetup setup_;
  mutable CouplingInn inn_;  // parameters set from x at each call
  mutable InnTape tape_;     // reused between calls so its buffers are allocated once
  Eigen::Matrix2Xd cycle_points_;
  Eigen::Matrix2Xd targets_;  // what sketch terms measure against (the sketch samples by default)
  PolylineDistance sketch_distance_;
  Eigen::VectorXd fixed_phases_;
};

}  // namespace sddt::solvers
