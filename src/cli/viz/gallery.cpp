// sddt gallery MODEL SKETCH [MODEL SKETCH ...] -o OUT.png [--columns C] [--tile PX]: the cycles
// figure of each (model, sketch) pair (base cycle blue, sketch green, learned cycle red, the
// Hausdorff witnesses black), titled by the model's file name and its H as a percentage of the
// bounding-box diagonal, tiled into one image: a dataset's fits at a glance.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "helper_programs.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/input_file.hpp"
#include "sddt/plot.hpp"

namespace sddt::cli {
namespace {

Command SetupGallery(CLI::App& app) {
  struct Options {
    std::vector<std::string> pairs;
    std::string output;
    int columns = 4, tile = 450;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("gallery", HelperDescription("gallery"));
  Input(sub->add_option("PAIRS", o->pairs, "MODEL SKETCH [MODEL SKETCH ...]")->required());
  Output(sub->add_option("-o,--output", o->output, "Image to write (PNG)")->required());
  sub->add_option("--columns", o->columns, "Tiles per row")
      ->transform(IntegerIn(1, 64))
      ->capture_default_str();
  sub->add_option("--tile", o->tile, "Width and height of each tile in pixels")
      ->transform(IntegerIn(200, 4000))
      ->capture_default_str();
  return {sub, [o]() {
            if (o->pairs.size() % 2 != 0) {
              std::cerr << "sddt gallery: expected MODEL SKETCH pairs, got " << o->pairs.size()
                        << " paths (the last one, " << o->pairs.back() << ", has no partner)\n";
              return static_cast<int>(kExitUsage);
            }
            const int count = static_cast<int>(o->pairs.size() / 2);
            const int columns = std::min(o->columns, count);
            const int rows = (count + columns - 1) / columns;
            // In 64 bits, and no larger than an image sddt would read back.
            const std::uint64_t pixels = std::uint64_t(columns) * std::uint64_t(o->tile) *
                                         std::uint64_t(rows) * std::uint64_t(o->tile);
            if (pixels > kMaxImagePixels) {
              std::cerr << "sddt gallery: " << count << " tiles of " << o->tile << " px in "
                        << columns << " columns make a " << columns * std::uint64_t(o->tile)
                        << "x" << rows * std::uint64_t(o->tile) << " sheet, more than "
                        << kMaxImagePixels << " pixels: use a smaller --tile or fewer pairs\n";
              return static_cast<int>(kExitUsage);
            }
            Image sheet(columns * o->tile, rows * o->tile);
            for (int i = 0; i < count; ++i) {
              const std::string& model_path = o->pairs[2 * i];
              const Model model = LoadModel(model_path);
              const SketchInput input = LoadSketchInput(o->pairs[2 * i + 1], DepthMode::kPlane);
              const AdmissibilityReport report =
                  CheckAdmissibility(input.points, {}, input.stroke_starts);
              PlotOptions options;
              options.width = options.height = o->tile;
              options.legend = false;
              options.title = std::filesystem::path(model_path).stem().string();
              // "whale.model" -> "whale"
              if (const auto dot = options.title.find('.'); dot != std::string::npos)
                options.title.resize(dot);
              const Plot plot =
                  RenderPlot(model, report.admissible ? report.cleaned : input.points, options);
              const int x0 = (i % columns) * o->tile, y0 = (i / columns) * o->tile;
              for (int y = 0; y < o->tile; ++y) {
                std::copy_n(plot.image.bgr.begin() + 3 * static_cast<std::ptrdiff_t>(y) * o->tile,
                            3 * o->tile,
                            sheet.bgr.begin() +
                                3 * (static_cast<std::ptrdiff_t>(y0 + y) * sheet.width + x0));
              }
            }
            WriteImage(sheet, o->output);
            std::cout << "wrote " << o->output << " (" << count << " tiles, " << sheet.width << "x"
                      << sheet.height << ")\n";
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(gallery, SetupGallery);

}  // namespace sddt::cli
