//! `quadlasso quality IN.msh [--json]`: quality statistics of a quad mesh.

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/run/report_json.h"

namespace quadlasso::cli {

namespace {
struct QualityArgs {
  std::string in;
  bool json = false;
};

}  // namespace

Command register_quality(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<QualityArgs>();
  CLI::App* cmd = app.add_subcommand("quality", "quality statistics of a quad mesh (Verdict metrics, signed)");
  cmd->add_option("mesh", args->in, "the .msh to measure")->required();
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  cmd->footer("Example: quadlasso quality disk.msh --json");
  return {cmd, [args]() {
    const MshDocument doc = load_mesh(args->in);
    const QualitySummary q = summarize_quality(doc.mesh);
    if (args->json) {
      fmt::print("{}\n", quality_json(q).dump(2));
      return 0;
    }
    fmt::print("{}\n", args->in);
    fmt::print("  quads                 {}\n", q.quads);
    fmt::print("  nodes                 {}\n", q.nodes);
    fmt::print("  scaled Jacobian       min {}  mean {}\n", num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian));
    fmt::print("  inverted quads        {}\n", q.inverted);
    fmt::print("  shape                 min {}  mean {}\n", num(q.min_shape), num(q.mean_shape));
    fmt::print("  condition             max {}\n", num(q.max_condition));
    fmt::print("  angles (degrees)      min {}  max {}\n", num(q.min_angle_deg, 1), num(q.max_angle_deg, 1));
    fmt::print("  aspect ratio          max {}\n", num(q.max_aspect_ratio));
    fmt::print("  area                  {}\n", fmt::format("{:.6g}", q.area));
    std::string val;
    for (auto& [k, n] : q.valence) val += fmt::format(" {}:{}", k, n);
    fmt::print("  interior valence     {}\n", val.empty() ? " none" : val);
    std::string hist;
    for (std::size_t i = 0; i < q.sj_histogram.size(); ++i) hist += fmt::format(" {}", q.sj_histogram[i]);
    fmt::print("  scaled Jacobian bins {}  (tenths from 0 to 1)\n", hist);
    return 0;
  }};
}

}  // namespace quadlasso::cli
