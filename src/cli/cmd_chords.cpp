//! `quadlasso chords IN.msh [--json]`: the chords of the dual (paper, section 2).

#include <algorithm>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "quadlasso/dual/chords.h"

namespace quadlasso::cli {

namespace {
struct ChordArgs {
  std::string in;
  bool json = false;
};
}  // namespace

Command register_chords(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<ChordArgs>();
  CLI::App* cmd = app.add_subcommand("chords", "the chords of a quad mesh: straight, circular, self-crossing");
  cmd->add_option("mesh", args->in, "the .msh to analyse")->required();
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  cmd->footer("Example: quadlasso chords annulus.msh --json");
  return {cmd, [args]() {
    const MshDocument doc = load_mesh(args->in);
    const ChordSet set = extract_chords(doc.mesh);
    std::vector<std::size_t> lengths;
    for (const Chord& c : set.chords) lengths.push_back(c.length());
    if (args->json) {
      nlohmann::json j;
      j["chords"] = set.chords.size();
      j["straight"] = set.straight();
      j["circular"] = set.circular();
      j["self_crossing"] = set.self_crossing();
      j["self_adjacent"] = set.self_adjacent();
      j["lengths"] = lengths;
      fmt::print("{}\n", j.dump());
      return 0;
    }
    std::size_t longest = lengths.empty() ? 0 : *std::max_element(lengths.begin(), lengths.end());
    fmt::print("{}: {} chords ({} straight, {} circular), {} self-crossing, {} running alongside themselves, "
               "longest {} quads\n",
               args->in, set.chords.size(), set.straight(), set.circular(), set.self_crossing(), set.self_adjacent(),
               longest);
    return 0;
  }};
}

}  // namespace quadlasso::cli
