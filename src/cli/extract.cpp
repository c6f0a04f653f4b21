// sddt extract IMAGE -o OUTLINE.csv: the outer boundary of the largest shape of a silhouette image
// as a sketch in pixel units (y flipped, so not mirrored), see include/sddt/silhouette.hpp.
#include <iostream>
#include <memory>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sddt/error.hpp"
#include "sddt/silhouette.hpp"

namespace sddt::cli {
namespace {

Command SetupExtract(CLI::App& app) {
  struct Options {
    std::string image;
    std::string output;
    int threshold = -1;
    SilhouetteOptions silhouette;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "extract",
      "Extract the outline of the largest shape of a silhouette image as a sketch (pixel units, y "
      "up, counter-clockwise)");
  Input(sub->add_option(
               "IMAGE", options->image,
               "Silhouette image (PNG, JPG, BMP, GIF frame): a dark shape on light ground, or an "
               "alpha mask (used automatically when the alpha channel varies)")
            ->required());
  Output(sub->add_option("-o,--output", options->output, "Outline CSV to write (x,y)")->required());
  sub->add_option("--threshold", options->threshold,
                  "Threshold 0..255 (default: Otsu on the luminance, 127 on alpha)")
      ->transform(IntegerIn(0, 255));
  sub->add_flag("--alpha", options->silhouette.use_alpha,
                "Use the alpha channel as the mask (an error when the image has none)");
  sub->add_flag("--invert", options->silhouette.invert,
                "Light shape on dark ground (with --alpha: the transparent part is the shape)");
  sub->add_option("--smooth", options->silhouette.smooth_sigma,
                  "Gaussian smoothing along the outline, sigma in pixels (sub-pixel outline)")
      ->transform(NonNegativeNumber());
  sub->add_option("--close", options->silhouette.close_radius,
                  "Morphological closing radius in pixels (fills gaps), applied first")
      ->transform(IntegerIn(0, 1000));
  sub->add_option("--open", options->silhouette.open_radius,
                  "Morphological opening radius in pixels (removes specks and spurs)")
      ->transform(IntegerIn(0, 1000));
  sub->add_flag("--largest", options->silhouette.accept_largest,
                "Take the largest shape even when others of comparable size exist");
  return {sub, [options]() {
            SilhouetteOptions silhouette = options->silhouette;
            if (options->threshold >= 0) silhouette.threshold = options->threshold;
            const Outline outline = ExtractSilhouette(options->image, silhouette);
            WriteFileAtomically(options->output, OutlineToCsv(outline));
            std::cout << "wrote " << options->output << ": " << outline.points.cols()
                      << " points, area " << outline.area << " px^2 of a " << outline.width << "x"
                      << outline.height << " image, mask " << outline.mask_source << " threshold "
                      << outline.threshold << ", " << outline.holes
                      << (outline.holes == 1 ? " hole" : " holes") << " ignored";
            if (outline.shape_areas.size() > 1) {
              std::cout << ", " << outline.shape_areas.size() - 1 << " smaller shape"
                        << (outline.shape_areas.size() == 2 ? "" : "s") << " ignored";
            }
            std::cout << "\n";
            return kExitOk;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(extract, SetupExtract);
}  // namespace sddt::cli
