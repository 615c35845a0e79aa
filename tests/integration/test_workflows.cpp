// The scripts users run (workflows/), the solver that consumes the output (GetDP, through
// workflows/solver/) and another reader of it (meshio): each run for real, from the source tree,
// with the quadlasso command under test (the scripts take it from $QUADLASSO instead of building
// the release preset).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "integration/support.h"
#include "integration/workflow_support.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;
namespace fs = std::filesystem;

namespace {

// The far field of geo/far-field.geo that workflows/quickstart coarsens: everything outside the
// 4 x 4 square around the cylinder (centre (6, 5), radius 0.5). The README's solver figures are
// for this region.
const char* kFarField = "box:0,0,4,10+box:8,0,20,10+box:4,0,8,3+box:4,7,8,10";

ProgramOptions in_workflow_env(const std::string& cwd = {}) {
  ProgramOptions o;
  o.env = workflow_env();
  o.cwd = cwd;
  return o;
}

std::string second_line(const std::string& path) {
  const std::string t = read_text(path);
  const std::size_t a = t.find('\n');
  if (a == std::string::npos) return {};
  return t.substr(a + 1, t.find('\n', a + 1) - a - 1);
}

std::size_t lines_of(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

// 12345 as the tables print it: "12,345".
std::string with_commas(std::size_t n) {
  std::string d = std::to_string(n);
  for (int i = static_cast<int>(d.size()) - 3; i > 0; i -= 3) d.insert(static_cast<std::size_t>(i), ",");
  return d;
}

}  // namespace

TEST(Workflows, EveryScriptHasHelpAndWritesNothing) {
  std::vector<std::string> scripts;
  for (const std::string& sub : {std::string(), std::string("solver/")})
    for (const auto& e : fs::directory_iterator(workflow(sub)))
      if (e.is_regular_file() && (fs::status(e.path()).permissions() & fs::perms::owner_exec) != fs::perms::none)
        scripts.push_back(sub + e.path().filename().string());
  std::sort(scripts.begin(), scripts.end());
  for (const char* mine : {"geo-to-mesh", "coarsen-for-solver", "quickstart", "solver/solve", "solver/compare"})
    EXPECT_NE(std::find(scripts.begin(), scripts.end(), mine), scripts.end()) << mine << " is missing or not executable";
  for (const std::string& s : scripts) {
    const std::string dir = scratch_dir("help");
    const RunResult r = run_program({workflow(s), "--help"}, in_workflow_env(dir));
    EXPECT_EQ(r.exit_code, 0) << s << ": " << r.err;
    EXPECT_GE(lines_of(r.out), 2u) << s << " --help says too little: " << r.out;
    EXPECT_TRUE(files_in(dir).empty()) << s << " --help wrote files";
  }
  // The scripts of this project's main jobs show an example.
  for (const char* s : {"geo-to-mesh", "coarsen-for-solver", "quickstart", "solver/solve", "solver/compare"})
    EXPECT_NE(run_program({workflow(s), "--help"}, in_workflow_env()).out.find("Example"), std::string::npos) << s;
}

TEST(Workflows, GeoToMeshWritesMeshReportAndPicture) {
  const std::string dir = scratch_dir("geo-to-mesh");
  const RunResult r = run_program({workflow("geo-to-mesh"), model("annulus.geo"), "-o", dir}, in_workflow_env());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"annulus.msh", "annulus.quality.json", "annulus.svg"}));
  const MshDocument doc = read_document(dir + "/annulus.msh");
  EXPECT_TRUE(check_validity(doc.mesh, doc.build_problems).ok());
  EXPECT_EQ(second_line(dir + "/annulus.msh"), "4.1 0 8");
  const nlohmann::json q = nlohmann::json::parse(read_text(dir + "/annulus.quality.json"));
  EXPECT_EQ(q.at("quads").get<std::size_t>(), doc.mesh.n_quads());
  EXPECT_EQ(q.at("inverted").get<std::size_t>(), 0u);
  const std::string svg = read_text(dir + "/annulus.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);

  // msh 2.2, another name.
  const RunResult r22 =
      run_program({workflow("geo-to-mesh"), model("annulus.geo"), "-o", dir, "--format", "msh22", "--name", "ring22"}, in_workflow_env());
  ASSERT_EQ(r22.exit_code, 0) << r22.err;
  EXPECT_EQ(second_line(dir + "/ring22.msh"), "2.2 0 8");
  EXPECT_EQ(read_document(dir + "/ring22.msh").mesh.n_quads(), doc.mesh.n_quads());
}

TEST(Workflows, GeoToMeshRefusesBadInputWithOneLineAndNoFiles) {
  const std::string dir = scratch_dir("geo-to-mesh-bad");
  const std::string out = dir + "/out";
  struct Case {
    std::vector<std::string> args;
    int code;
  };
  const std::vector<Case> cases = {
      {{model("no-such-model.geo"), "-o", out}, 3},
      {{model("annulus.geo"), "-o", out, "--colour", "red"}, 2},
      {{"-o", out}, 2},
      {{model("annulus.geo"), "-o", out, "--format", "msh3"}, 2},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv{workflow("geo-to-mesh")};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const RunResult r = run_program(argv, in_workflow_env());
    EXPECT_EQ(r.exit_code, c.code) << r.err;
    EXPECT_EQ(lines_of(r.err), 1u) << r.err;
    EXPECT_TRUE(!exists(out) || files_in(out).empty()) << r.err;
  }
}

TEST(Workflows, CoarsenForSolverWritesBothFormatsReportPictureAndLog) {
  const std::string input = meshed("plate-hole.geo");
  const MshDocument before = read_document(input);
  const std::string dir = scratch_dir("coarsen-for-solver");
  const RunResult r = run_program({workflow("coarsen-for-solver"), input, "--region", "box:2.2,0,4,2", "-o", dir, "--format", "both",
                                   "--log", "--name", "plate"},
                                  in_workflow_env());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"plate.json", "plate.msh", "plate.qlog", "plate.svg", "plate.v22.msh"}));
  EXPECT_EQ(second_line(dir + "/plate.msh"), "4.1 0 8");
  EXPECT_EQ(second_line(dir + "/plate.v22.msh"), "2.2 0 8");
  const MshDocument m41 = read_document(dir + "/plate.msh");
  const MshDocument m22 = read_document(dir + "/plate.v22.msh");
  EXPECT_TRUE(check_validity(m41.mesh, m41.build_problems).ok());
  EXPECT_LT(m41.mesh.n_quads(), before.mesh.n_quads());
  EXPECT_EQ(m22.mesh.n_quads(), m41.mesh.n_quads());
  EXPECT_EQ(m22.mesh.n_nodes(), m41.mesh.n_nodes());
  EXPECT_EQ(summarize_quality(m22.mesh).area, summarize_quality(m41.mesh).area);

  const nlohmann::json rep = nlohmann::json::parse(read_text(dir + "/plate.json"));
  EXPECT_EQ(rep.at("quads_after").get<std::size_t>(), m41.mesh.n_quads());
  // The table: one row per figure, before and after.
  EXPECT_NE(r.out.find("quads"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(std::to_string(before.mesh.n_quads())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(std::to_string(m41.mesh.n_quads())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("region quads"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scaled Jacobian, min"), std::string::npos) << r.out;

  // The log goes with the msh 4.1 file and gives back the input exactly.
  const std::string back = scratch_dir("coarsen-for-solver-back") + "/back.msh";
  const RunResult rr = run_cli({"restore", dir + "/plate.msh", "--log", dir + "/plate.qlog", "-o", back, "-q"});
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  EXPECT_EQ(read_text(back), read_text(input));
}

TEST(Workflows, CoarsenForSolverRefusesBadInputWithOneLineAndNoFiles) {
  const std::string input = meshed("annulus.geo");
  const std::string dir = scratch_dir("coarsen-for-solver-bad");
  const std::string out = dir + "/out";
  struct Case {
    std::vector<std::string> args;
    int code;
  };
  const std::vector<Case> cases = {
      {{input, "-o", out, "--region", "box:50,50,60,60"}, 10},  // selects nothing
      {{input, "-o", out}, 2},                                   // nothing to coarsen
      {{input, "-o", out, "--region", "disk:0,0,1.5", "--format", "msh3"}, 2},
      {{dir + "/missing.msh", "-o", out, "--region", "disk:0,0,1.5"}, 3},
      {{input, "-o", out, "--region", "disk:0,0,1.5", "--ratio", "2"}, 2},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv{workflow("coarsen-for-solver")};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const RunResult r = run_program(argv, in_workflow_env());
    EXPECT_EQ(r.exit_code, c.code) << r.err;
    EXPECT_EQ(lines_of(r.err), 1u) << r.err;
    EXPECT_TRUE(!exists(out) || files_in(out).empty()) << r.err;
  }
}

TEST(Workflows, QuickstartMeshesAndCoarsensAModel) {
  // The default model takes a minute on a busy machine: the same steps on a smaller model and
  // region. The far-field region itself is exercised by the solver test below.
  const std::string dir = scratch_dir("quickstart");
  const RunResult r =
      run_program({workflow("quickstart"), "-o", dir, model("plate-hole.geo"), "box:2.2,0,4,2"}, in_workflow_env());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{"plate-hole.coarse.json", "plate-hole.coarse.msh", "plate-hole.coarse.qlog",
                                                     "plate-hole.coarse.svg", "plate-hole.coarse.v22.msh", "plate-hole.msh",
                                                     "plate-hole.quality.json", "plate-hole.svg"}));
  EXPECT_NE(r.out.find("region quads"), std::string::npos) << r.out;
  EXPECT_LT(read_document(dir + "/plate-hole.coarse.msh").mesh.n_quads(), read_document(dir + "/plate-hole.msh").mesh.n_quads());
}

// GetDP solves the potential flow past the cylinder on the fine mesh and on the mesh coarsened
// in the far field; near the body, where the mesh was kept, the answer must not move by 1%.
TEST(Solver, CoarsenedFarFieldGivesTheSameFlowNearTheBody) {
  const std::string dir = scratch_dir("solver");
  const std::string fine = dir + "/far-field.msh";
  const RunResult m = run_cli({"mesh", model("far-field.geo"), "-o", fine, "--format", "msh22", "-q"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const RunResult c = run_program(
      {workflow("coarsen-for-solver"), fine, "--region", kFarField, "--format", "msh22", "-o", dir}, in_workflow_env());
  ASSERT_EQ(c.exit_code, 0) << c.out << c.err;
  const std::string coarse = dir + "/far-field.coarse.v22.msh";
  const RunResult s = run_program({workflow("solver/compare"), fine, coarse, "-o", dir + "/compare.json", "--max-change", "1"});
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  const nlohmann::json j = nlohmann::json::parse(read_text(dir + "/compare.json"));
  const auto fine_unknowns = j.at("fine").at("unknowns").get<long>();
  const auto coarse_unknowns = j.at("coarse").at("unknowns").get<long>();
  // Unknowns: the nodes less the ones the inflow and outflow conditions fix.
  EXPECT_GT(fine_unknowns, 6000);
  EXPECT_LT(coarse_unknowns, fine_unknowns * 3 / 4);
  EXPECT_LT(j.at("max_speed_change_percent").get<double>(), 1.0);
  EXPECT_LT(j.at("max_phi_change_percent").get<double>(), 1.0);
  // A real flow: it speeds up over the top and bottom of the cylinder (to about 1.44 U on the
  // probe ring, the potential-flow value 1 + 0.5^2 / 0.75^2) and slows down in front and behind.
  double top = 0, front = 1e9;
  for (const auto& p : j.at("probes")) {
    top = std::max(top, p.at("speed_fine").get<double>());
    front = std::min(front, p.at("speed_fine").get<double>());
  }
  EXPECT_NEAR(top, 1.44, 0.03);
  EXPECT_LT(front, 0.7);

  // A mesh GetDP cannot read is refused with a message that says what to do.
  const RunResult bad = run_program({workflow("solver/solve"), meshed("annulus.geo")});
  EXPECT_EQ(bad.exit_code, 4) << bad.err;
  EXPECT_NE(bad.err.find("--format msh22"), std::string::npos) << bad.err;
}

// meshio (Debian's python3-meshio, for the system's Python) reads both output formats with every
// physical group and the same number of elements in each as quadlasso wrote.
TEST(Meshio, ReadsBothOutputFormatsWithAllPhysicalGroups) {
  const std::string script = std::string(QUADLASSO_SOURCE_DIR) + "/tests/integration/read_with_meshio.py";
  struct Model {
    const char* geo;
    const char* region;
  };
  for (const Model& mdl : {Model{"plate-hole.geo", "box:2.2,0,4,2"}, Model{"l-bracket.geo", "box:0,1.5,1,3"}}) {
    const std::string dir = scratch_dir("meshio");
    std::vector<std::string> files{meshed(mdl.geo)};
    for (const char* format : {"msh41", "msh22"}) {
      const std::string out = dir + "/" + format + ".msh";
      const RunResult r = run_cli({"coarsen", meshed(mdl.geo), "-o", out, "--region", mdl.region, "--format", format, "-q"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      files.push_back(out);
    }
    for (const std::string& f : files) {
      SCOPED_TRACE(f);
      const RunResult r = run_program({"/usr/bin/python3", script, f});
      ASSERT_EQ(r.exit_code, 0) << r.err << "(meshio is Debian's python3-meshio, listed in workflows/lib/packages.txt)";
      const nlohmann::json j = nlohmann::json::parse(r.out);
      const MshDocument doc = read_document(f);
      EXPECT_EQ(j.at("points").get<std::size_t>(), doc.mesh.n_nodes());
      EXPECT_EQ(j.at("cells").at("quad").get<std::size_t>(), doc.mesh.n_quads());
      EXPECT_EQ(j.at("cells").value("line", std::size_t{0}), doc.mesh.n_lines());

      // What quadlasso wrote: each group's elements of its dimension.
      std::map<std::pair<int, int>, std::set<int>> entities_of;  // (dim, physical) -> entities
      for (const MshEntity& e : doc.header.entities)
        for (int p : e.physicals) entities_of[{e.dim, std::abs(p)}].insert(e.tag);
      std::set<std::tuple<std::string, int, int, std::size_t>> expected, found;
      for (const MshPhysicalName& p : doc.header.physical_names) {
        const std::set<int>& ents = entities_of[{p.dim, p.tag}];
        std::size_t n = 0;
        if (p.dim == 2)
          for (std::size_t i = 0; i < doc.mesh.quad_capacity(); ++i) {
            const Quad q(static_cast<std::uint32_t>(i));
            n += !doc.mesh.is_deleted(q) && ents.count(doc.mesh.surface(q));
          }
        if (p.dim == 1)
          for (std::size_t i = 0; i < doc.mesh.line_capacity(); ++i) {
            const Line l(static_cast<std::uint32_t>(i));
            n += !doc.mesh.is_deleted(l) && ents.count(doc.mesh.curve(l));
          }
        EXPECT_GT(n, 0u) << p.name;
        expected.insert({p.name, p.dim, p.tag, n});
      }
      for (const auto& g : j.at("physical"))
        found.insert({g.at("name").get<std::string>(), g.at("dim").get<int>(), g.at("tag").get<int>(), g.at("elements").get<std::size_t>()});
      EXPECT_EQ(found, expected) << r.out;
    }
  }
}

TEST(Workflows, MovingFrontKeepsTheFrontOriginalAndEndsWithTheOriginalMesh) {
  // The small case: the model at twice its element size, two steps. Each row of the table has
  // every original quad near the front back; the whole restore at the end is the original mesh.
  const std::string dir = scratch_dir("moving-front");
  const RunResult r =
      run_program({workflow("moving-front"), "--size-factor", "2", "--steps", "2", "-o", dir + "/out"}, in_workflow_env(dir));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("moving-front: OK: the whole restore of the chained log is"), std::string::npos) << r.out;
  const std::string tsv = read_text(dir + "/out/far-field.front.tsv");
  std::vector<std::vector<std::string>> rows;
  std::size_t at = 0;
  while (at < tsv.size()) {
    const std::size_t end = tsv.find('\n', at);
    std::vector<std::string> cells;
    std::size_t c = at;
    while (true) {
      const std::size_t tab = tsv.find('\t', c);
      if (tab == std::string::npos || tab > end) {
        cells.push_back(tsv.substr(c, end - c));
        break;
      }
      cells.push_back(tsv.substr(c, tab - c));
      c = tab + 1;
    }
    rows.push_back(cells);
    at = end + 1;
  }
  ASSERT_EQ(rows.size(), 4u) << tsv;  // the header and steps 0, 1, 2
  const std::size_t fine = read_document(dir + "/out/far-field.front.start.msh").mesh.n_quads();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 7u) << tsv;
    EXPECT_EQ(rows[i][0], std::to_string(i - 1));
    EXPECT_LT(std::stoul(rows[i][2]), fine) << "step " << i - 1 << " is not coarsened";
    EXPECT_GT(std::stoul(rows[i][3]), 0u);
    const std::string& near = rows[i][4];
    const std::size_t slash = near.find('/');
    ASSERT_NE(slash, std::string::npos) << near;
    EXPECT_EQ(near.substr(0, slash), near.substr(slash + 1)) << "step " << i - 1 << ": not every quad near the front is original";
    EXPECT_GT(std::stoul(near.substr(slash + 1)), 20u);
    if (i > 1) {
      EXPECT_LT(std::stod(rows[i][5]), 0.5) << "the potential carried to the new mesh is far from the one solved on it";
    }
  }
  // The last mesh carries the potential as a view.
  const MshDocument last = read_document(dir + "/out/far-field.front.2.msh");
  ASSERT_EQ(last.views.size(), 1u);
  EXPECT_EQ(last.views[0].name(), "phi");
  EXPECT_EQ(last.views[0].tags.size(), last.mesh.n_nodes());
}

TEST(Workflows, ReachTabulatesEachRunFromItsReport) {
  // One small model: the table's rows are the reports' figures, and the three forms of the size
  // field (expression, .geo Box field, view) ask the same sizes, so they coarsen the same way.
  const std::string dir = scratch_dir("reach");
  const RunResult r = run_program({workflow("reach"), "-o", dir, model("tilted-plate.geo")}, in_workflow_env());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string m = dir + "/tilted-plate";
  for (const char* f : {"size.expr", "fields.geo", "view.pos", "ratio.json", "expression.json", "geo.json", "view.json"})
    EXPECT_TRUE(exists(m + "/" + f)) << f;
  auto report = [&](const std::string& run) { return nlohmann::json::parse(read_text(m + "/" + run + ".json")); };
  const nlohmann::json ratio = report("ratio"), expr = report("expression"), geo = report("geo"), view = report("view");
  EXPECT_EQ(expr["size_field"]["kind"], "expression");
  EXPECT_EQ(geo["size_field"]["kind"], "geo");
  EXPECT_EQ(view["size_field"]["kind"], "view");
  EXPECT_GT(expr["removed"].get<long>(), 0);
  for (const nlohmann::json* other : {&geo, &view}) {
    EXPECT_EQ((*other)["goal"], expr["goal"]);
    EXPECT_EQ((*other)["removed"], expr["removed"]);
    EXPECT_EQ((*other)["passes"].size(), expr["passes"].size());
  }
  const std::size_t quads = read_document(m + "/fine.msh").mesh.n_quads();
  EXPECT_EQ(ratio["quads_before"].get<std::size_t>(), quads);
  const std::string table = read_text(dir + "/table.md");
  EXPECT_NE(r.out.find(table), std::string::npos) << "the table printed is not table.md";
  const std::string ratio_row = fmt::format("| tilted-plate | {} | `--ratio` | {} | {} | ", with_commas(quads),
                                            with_commas(ratio["goal"].get<std::size_t>()), with_commas(ratio["removed"].get<std::size_t>()));
  EXPECT_NE(table.find(ratio_row), std::string::npos) << ratio_row << "\n" << table;
  const std::string field_row = fmt::format("| | | expression = `.geo` field = view | {} | {} | ", with_commas(expr["goal"].get<std::size_t>()),
                                            with_commas(expr["removed"].get<std::size_t>()));
  EXPECT_NE(table.find(field_row), std::string::npos) << field_row << "\n" << table;
  EXPECT_NE(read_text(dir + "/passes.md").find("| tilted-plate | `--ratio` | "), std::string::npos);
}
