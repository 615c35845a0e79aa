//! The `quadlasso` command: a thin shell over the library, one file per subcommand.

#include <unistd.h>

#include <csignal>
#include <cstring>
#include <exception>
#include <vector>

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/mesher.h"
#include "quadlasso/io/atomic_file.h"

namespace {

extern "C" void on_signal(int sig) {
  // Too late to stop once outputs are being renamed into place: the run finishes them and ends
  // as if the signal had come after it.
  if (quadlasso::outputs_committing()) return;
  // Only async-signal-safe calls here: stop a running Gmsh, remove temporaries, say why, leave.
  quadlasso::stop_gmsh();
  quadlasso::remove_all_temporaries();
  const char* msg = sig == SIGINT ? "quadlasso: interrupted (SIGINT); no output written\n"
                                  : "quadlasso: terminated (SIGTERM); no output written\n";
  ssize_t rc = ::write(STDERR_FILENO, msg, std::strlen(msg));
  (void)rc;
  ::_exit(static_cast<int>(quadlasso::ExitCode::interrupted));
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sa.sa_flags = SA_RESTART;  // the handler may return (see above): system calls carry on
  sigemptyset(&sa.sa_mask);
  // One signal at a time: a second one while the handler cleans up waits (the handler exits).
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Past a file-size limit (ulimit -f) a write then fails with EFBIG and is reported like a full
  // disk, temporary removed, instead of the process being killed with its temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace quadlasso;
  install_signal_handlers();
  CLI::App app{"quadlasso: local coarsening of conformal all-quadrilateral meshes (Gmsh .msh)"};
  app.set_version_flag("--version", "quadlasso 0.1.0");
  app.require_subcommand(1);
  app.fallthrough();  // global flags such as --quiet also after the subcommand
  app.footer("Run `quadlasso COMMAND --help` for a command's options and an example.");
  cli::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "no progress or warnings on stderr");

  std::vector<cli::Command> commands;
  for (cli::Registrar reg : {&cli::register_mesh, &cli::register_quality, &cli::register_check, &cli::register_chords, &cli::register_coarsen,
                              &cli::register_render, &cli::register_restore})
    commands.push_back(reg(app, global));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    // CLI11 says only "A subcommand is required" for a misspelt command: name it.
    if (app.get_subcommands().empty()) {
      std::string names;
      for (const cli::Command& c : commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
      for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') {
          what = fmt::format("unknown command '{}' (commands: {})", argv[i], names);
          break;
        }
    }
    fmt::print(stderr, "quadlasso: error: {} (see quadlasso --help)\n", what);
    return static_cast<int>(ExitCode::usage);
  }

  try {
    for (const cli::Command& c : commands)
      if (c.app->parsed()) return c.run();
    return static_cast<int>(ExitCode::usage);
  } catch (const Error& e) {
    fmt::print(stderr, "quadlasso: error: {}\n", e.what());
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "quadlasso: error: out of memory\n");
    return static_cast<int>(ExitCode::internal);
  } catch (const std::exception& e) {
    fmt::print(stderr, "quadlasso: internal error: {}\n", e.what());
    return static_cast<int>(ExitCode::internal);
  }
}
