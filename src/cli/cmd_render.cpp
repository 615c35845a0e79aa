//! `quadlasso render IN.msh -o OUT.svg [--color quality|surface|region] [--compare OTHER.msh]
//! [--histogram] [--title TEXT] [--size-field SPEC [--trigger T]]`: an SVG picture of a quad mesh, or
//! of two side by side; with a size field, the quads it finds too fine are the region.

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/size_field.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/report/svg.h"

namespace quadlasso::cli {

namespace {
struct RenderArgs {
  std::string in, out, color = "quality", compare;
  std::string size_field;  // --size-field: the region is the quads it finds too fine
  double trigger = -1;
  std::vector<std::string> titles;
  bool histogram = false;
  double width = 900;
};

SvgColor parse_color(const std::string& name, bool has_size_field) {
  if (name == "quality") return SvgColor::quality;
  if (name == "surface") return SvgColor::surface;
  if (name == "region" && has_size_field) return SvgColor::region;
  if (name == "region")
    throw InputError(
        "--color region needs a region: give --size-field SPEC (the quads it finds too fine), or use "
        "`quadlasso coarsen --svg`",
        ExitCode::usage);
  throw InputError(fmt::format("unknown --color '{}' (use quality, surface or region)", name), ExitCode::usage);
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }
}  // namespace

Command register_render(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "draw a quad mesh (or two side by side) as an SVG picture");
  cmd->add_option("mesh", args->in, "the .msh to draw")->required();
  cmd->add_option("-o,--output", args->out, "the .svg to write")->required();
  CLI::Option* color = cmd->add_option(
      "--color", args->color,
      "quad fill: quality (signed scaled Jacobian, default), surface (one colour per surface) or region (with "
      "--size-field: the quads it finds too fine)");
  cmd->add_option("--compare", args->compare, "a second .msh drawn beside the first at the same scale");
  cmd->add_flag("--histogram", args->histogram, "a scaled-Jacobian histogram under each mesh");
  cmd->add_option("--title", args->titles,
                  "panel title instead of the file name; give it twice with --compare for the second panel")
      ->allow_extra_args(false);
  cmd->add_option("--size-field", args->size_field,
                  "colour the quads this size field finds too fine (a MathEval expression, a .geo or a .pos/.msh view; "
                  "implies --color region)");
  cmd->add_option("--trigger", args->trigger,
                  "with --size-field: too fine where the wanted size is at least this times the quad's own (default 1.5)");
  cmd->add_option("--width", args->width, "picture width in pixels (default 900)")->check(CLI::Range(200.0, 20000.0));
  cmd->footer(
      "Example: quadlasso render disk.msh -o disk.svg --histogram\n"
      "         quadlasso render before.msh --compare after.msh -o compare.svg --title before --title after\n"
      "         quadlasso render far-field.msh -o fine.svg --size-field \"0.19+0.19*Step(Sqrt((x-6)^2+(y-5)^2)-3)\"");
  return {cmd, [args, color, &global]() {
            SvgOptions opt;
            const bool by_size = !args->size_field.empty();
            if (by_size && color->count() == 0) args->color = "region";
            if (by_size && args->color != "region")
              throw InputError("--size-field goes with --color region", ExitCode::usage);
            if (!by_size && args->trigger != -1) throw InputError("--trigger goes with --size-field", ExitCode::usage);
            const double trigger = args->trigger == -1 ? 1.5 : args->trigger;
            if (!(trigger >= 1) || !std::isfinite(trigger))
              throw InputError(fmt::format("--trigger must be a number of at least 1, not {}", trigger), ExitCode::usage);
            opt.color = parse_color(args->color, by_size);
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
            std::optional<GmshSession> gmsh;
            std::optional<SizeField> field;
            if (by_size) {
              gmsh.emplace();
              field.emplace(*gmsh, args->size_field);
            }
            std::vector<SvgPanel> panels;
            const std::string paths[2] = {args->in, args->compare};
            for (std::size_t i = 0; i < docs.size(); ++i) {
              for (const std::string& w : docs[i].warnings) warn(global, w);
              SvgPanel p;
              p.mesh = &docs[i].mesh;
              p.title = i < args->titles.size() ? args->titles[i] : file_name(paths[i]);
              if (field) p.region = too_fine_quads(docs[i].mesh, *field, trigger);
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
