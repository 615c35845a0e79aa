// The person at the terminal: progress on stderr only when it is a terminal and not --quiet,
// never on stdout (so never in --json output); every command's --help with an example; and
// docs/CLI.md, the command reference, naming every command and option the --help shows.

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "integration/support.h"
#include "integration/workflow_support.h"
#include "quadlasso/core/errors.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

ProgramOptions on_terminal() {
  ProgramOptions o;
  o.stderr_on_terminal = true;
  return o;
}

std::vector<std::string> with_cli(std::vector<std::string> args) {
  args.insert(args.begin(), QUADLASSO_CLI);
  return args;
}

// The subcommands `quadlasso --help` lists.
std::vector<std::string> subcommands() {
  const RunResult r = run_cli({"--help"});
  std::vector<std::string> names;
  std::istringstream in(r.out);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      inside = true;
      continue;
    }
    if (!inside) continue;
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(\s+([a-z][a-z0-9-]*)\s+.*)")))
      names.push_back(m[1]);
    else if (!line.empty())
      break;
  }
  return names;
}

// The long options a --help text lists ("  -o,--output TEXT   ..." gives "--output").
std::set<std::string> options_of(const std::string& help) {
  std::set<std::string> opts;
  std::istringstream in(help);
  std::string line;
  const std::regex option(R"(^\s+(?:-[A-Za-z],)?(--[a-z0-9][a-z0-9-]*).*)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, option)) opts.insert(m[1]);
  }
  return opts;
}

// The text of docs/CLI.md from the heading "## `quadlasso NAME" to the next "## " heading.
std::string section(const std::string& doc, const std::string& heading) {
  const std::size_t at = doc.find("\n## " + heading);
  if (at == std::string::npos) return {};
  const std::size_t end = doc.find("\n## ", at + 1);
  return doc.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

// The options a section's option table documents: rows starting "| `--name".
std::set<std::string> documented_options(const std::string& text) {
  std::set<std::string> opts;
  const std::regex row(R"(\|\s*`(?:-[A-Za-z],\s*)?(--[a-z0-9][a-z0-9-]*))");
  for (std::sregex_iterator it(text.begin(), text.end(), row), end; it != end; ++it) opts.insert((*it)[1]);
  return opts;
}

}  // namespace

TEST(Terminal, CoarsenShowsProgressOnATerminalAndNowhereElse) {
  const std::string input = meshed("disk.geo");
  const std::string dir = scratch_dir("progress");
  const std::vector<std::string> args = {"coarsen", input, "-o", dir + "/c.msh", "--region", "disk:0,0,0.3"};

  const RunResult tty = run_program(with_cli(args), on_terminal());
  ASSERT_EQ(tty.exit_code, 0) << tty.err;
  EXPECT_NE(tty.err.find("coarsening " + input), std::string::npos) << tty.err;
  EXPECT_TRUE(std::regex_search(tty.err, std::regex(R"(pass 1: \d+ quads removed, \d+ in the mesh, \d+ left in the region, [0-9.]+ s)")))
      << tty.err;
  EXPECT_EQ(tty.out.find("pass 1:"), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("c.msh: "), std::string::npos) << tty.out;

  // --max-passes bounds the count, and the progress says so.
  std::vector<std::string> bounded = args;
  bounded.insert(bounded.end(), {"--max-passes", "3"});
  const RunResult b = run_program(with_cli(bounded), on_terminal());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.err.find("pass 1 of at most 3: "), std::string::npos) << b.err;

  // --quiet: nothing at all, on either stream.
  std::vector<std::string> quiet = args;
  quiet.push_back("--quiet");
  const RunResult q = run_program(with_cli(quiet), on_terminal());
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(q.err, "");
  EXPECT_EQ(q.out, "");

  // Not a terminal (a pipe, a log file): no progress.
  const RunResult piped = run_cli(args);
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err.find("pass 1"), std::string::npos) << piped.err;
}

TEST(Terminal, JsonOutputIsJsonAloneEvenOnATerminal) {
  const std::string input = meshed("annulus.geo");
  for (const char* cmd : {"quality", "chords"}) {
    const RunResult r = run_program(with_cli({cmd, input, "--json"}), on_terminal());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << cmd << ": " << r.out;
    EXPECT_EQ(r.err, "") << cmd;
  }
}

TEST(Terminal, EveryCommandHasHelpWithAnExample) {
  const std::vector<std::string> names = subcommands();
  for (const char* expected : {"mesh", "quality", "check", "chords", "coarsen", "render"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  for (const std::string& name : names) {
    const RunResult r = run_cli({name, "--help"});
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("Example: "), std::string::npos) << name << " --help has no example:\n" << r.out;
    EXPECT_NE(r.out.find("quadlasso " + name + " "), std::string::npos) << name << "'s example does not run it:\n" << r.out;
  }
  const RunResult top = run_cli({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("quadlasso COMMAND --help"), std::string::npos) << top.out;
}

TEST(CliReference, DocumentsEveryCommandAndOptionTheHelpShows) {
  const std::string doc = read_text(std::string(QUADLASSO_SOURCE_DIR) + "/docs/CLI.md");
  ASSERT_FALSE(doc.empty()) << "docs/CLI.md is missing";
  for (const std::string& name : subcommands()) {
    SCOPED_TRACE(name);
    const std::string text = section(doc, "`quadlasso " + name);
    ASSERT_FALSE(text.empty()) << "docs/CLI.md has no section \"## `quadlasso " << name << " ...`\"";
    const std::set<std::string> shown = options_of(run_cli({name, "--help"}).out);
    std::set<std::string> wanted = shown;
    wanted.erase("--help");
    const std::set<std::string> documented = documented_options(text);
    for (const std::string& o : wanted) EXPECT_TRUE(documented.count(o)) << o << " is in --help but not in docs/CLI.md";
    for (const std::string& o : documented) EXPECT_TRUE(shown.count(o)) << o << " is in docs/CLI.md but not in --help";
    EXPECT_NE(text.find("quadlasso " + name + " "), std::string::npos) << "no example";
  }
  // Global options and exit codes.
  const std::string global = section(doc, "Global options");
  EXPECT_EQ(documented_options(global), options_of(run_cli({"--help"}).out)) << "the global options of docs/CLI.md";
  const std::string codes = section(doc, "Exit codes");
  for (ExitCode c : {ExitCode::ok, ExitCode::check_failed, ExitCode::usage, ExitCode::input_missing, ExitCode::input_format,
                     ExitCode::invalid_mesh, ExitCode::gmsh_failed, ExitCode::output_failed, ExitCode::log_mismatch,
                     ExitCode::coarsen_failed, ExitCode::bad_spec, ExitCode::interrupted, ExitCode::internal})
    EXPECT_NE(codes.find("| " + std::to_string(static_cast<int>(c)) + " |"), std::string::npos)
        << "exit code " << static_cast<int>(c) << " is not in docs/CLI.md";
}
