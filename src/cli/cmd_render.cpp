//! `quadlasso render IN.msh -o OUT.svg [--color quality|surface] [--compare OTHER.msh]
//! [--histogram] [--title TEXT]`: an SVG picture of a quad mesh, or of two side by side.

#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/report/svg.h"

namespace quadlasso::cli {

namespace {
struct RenderArgs {
  std::string in, out, color = "quality", compare;
  std::vector<std::string> titles;
  bool histogram = false;
  double width = 900;
};

SvgColor parse_color(const std::string& name) {
  if (name == "quality") return SvgColor::quality;
  if (name == "surface") return SvgColor::surface;
  if (name == "region")
    throw InputError(
        "--color region needs a region, and render has none: regions come with `quadlasso coarsen --svg`; "
        "use --color quality or surface here",
        ExitCode::usage);
  throw InputError(fmt::format("unknown --color '{}' (use quality or surface)", name), ExitCode::usage);
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }
}  // namespace

Command register_render(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "draw a quad mesh (or two side by side) as an SVG picture");
  cmd->add_option("mesh", args->in, "the .msh to draw")->required();
  cmd->add_option("-o,--output", args->out, "the .svg to write")->required();
  cmd->add_option("--color", args->color,
                  "quad fill: quality (signed scaled Jacobian, default) or surface (one colour per surface)");
  cmd->add_option("--compare", args->compare, "a second .msh drawn beside the first at the same scale");
  cmd->add_flag("--histogram", args->histogram, "a scaled-Jacobian histogram under each mesh");
  cmd->add_option("--title", args->titles,
                  "panel title instead of the file name; give it twice with --compare for the second panel")
      ->allow_extra_args(false);
  cmd->add_option("--width", args->width, "picture width in pixels (default 900)")->check(CLI::Range(200.0, 20000.0));
  cmd->footer(
      "Example: quadlasso render disk.msh -o disk.svg --histogram\n"
      "         quadlasso render before.msh --compare after.msh -o compare.svg --title before --title after");
  return {cmd, [args, &global]() {
            SvgOptions opt;
            opt.color = parse_color(args->color);
            opt.histogram = args->histogram;
            opt.width_px = args->width;
            const std::size_t n_panels = args->compare.empty() ? 1 : 2;
            if (args->titles.size() > n_panels)
              throw InputError(fmt::format("--title given {} times for {} mesh{}", args->titles.size(), n_panels,
                                           n_panels == 1 ? "" : "es"),
                               ExitCode::usage);
            std::vector<MshDocument> docs;
            docs.push_back(load_mesh(args->in));
            if (!args->compare.empty()) docs.push_back(load_mesh(args->compare));
            std::vector<SvgPanel> panels;
            const std::string paths[2] = {args->in, args->compare};
            for (std::size_t i = 0; i < docs.size(); ++i) {
              for (const std::string& w : docs[i].warnings) warn(global, w);
              SvgPanel p;
              p.mesh = &docs[i].mesh;
              p.title = i < args->titles.size() ? args->titles[i] : file_name(paths[i]);
              panels.push_back(std::move(p));
            }
            const std::string svg = render_svg(panels, opt);
            write_file_atomically(args->out, svg);
            if (!global.quiet)
              fmt::print("{}: {} panel{}, {} bytes\n", args->out, panels.size(), panels.size() == 1 ? "" : "s",
                         svg.size());
            return 0;
          }};
}

}  // namespace quadlasso::cli
