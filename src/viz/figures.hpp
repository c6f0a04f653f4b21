#pragma once
// The panels of RenderPlot (plot.cpp): each draws one figure into a cell of the image and appends
// its PlotPanel (internal to sddt::viz).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "axes.hpp"
#include "sddt/base_system.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/model.hpp"
#include "sddt/plot.hpp"
#include "sddt/policy.hpp"
#include "sddt/sketch.hpp"

namespace sddt::plot_internal {

using View = Eigen::Matrix<double, 2, 3>;

inline View SurfaceView() { return (View() << 1, 0, 0, 0, 0, 1).finished(); }

// Everything the panels share, computed once.
struct Scene2 {
  const Model& model;
  Policy policy;
  BaseSystem base;
  Eigen::Matrix2Xd sketch, learned, base_cycle;  // sketch units
  std::optional<CycleEvaluation> evaluation;

  Scene2(const Model& m, const Eigen::Matrix2Xd& s, int samples)
      : model(m), policy(m), base(m.base), sketch(s) {
    learned = policy.LimitCycle(samples);
    base_cycle = FromNormalised(m.normalisation, base.SampleCycle(samples));
    if (sketch.cols() >= 3) evaluation = EvaluateCycle(model, sketch);
  }
  Bounds CycleBounds() const {
    Bounds b;
    b.Add(learned);
    b.Add(sketch);
    return b;
  }
};

// Without a legend (small tiles), the Hausdorff distance goes into the title.
void DrawCycles(const Scene2& s, cv::Mat& image, const cv::Rect& cell, std::vector<PlotPanel>* out,
                const std::string& title = "Cycles on the surface", bool with_legend = true);
void DrawField(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
               std::vector<PlotPanel>* out);
void DrawTransport(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                   std::vector<PlotPanel>* out);
void DrawCircles(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                 std::vector<PlotPanel>* out);
// Four views (front, top, side, oblique) of seeded 3D rollouts and the limit cycle.
void DrawTrajectories(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                      std::vector<PlotPanel>* out);
// Text only (no panel): the model, the fit to the sketch, the provenance, the colours.
void DrawInfo(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell);

}  // namespace sddt::plot_internal
