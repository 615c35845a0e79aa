#pragma once
//! \file common.h
//! What every subcommand shares: reading a mesh with the project's error policy, output
//! formats, and the registry of subcommands.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "quadlasso/io/msh_convert.h"

namespace quadlasso::cli {

//! Global flags.
struct GlobalOptions {
  bool quiet = false;
};

//! A subcommand registers its options on `app` and returns the function that runs it; that
//! function returns the exit code (errors are thrown as quadlasso::Error).
using Runner = std::function<int()>;
struct Command {
  CLI::App* app;
  Runner run;
};
using Registrar = Command (*)(CLI::App& app, const GlobalOptions& global);

Command register_mesh(CLI::App& app, const GlobalOptions& global);
Command register_quality(CLI::App& app, const GlobalOptions& global);
Command register_check(CLI::App& app, const GlobalOptions& global);
Command register_chords(CLI::App& app, const GlobalOptions& global);
Command register_coarsen(CLI::App& app, const GlobalOptions& global);
Command register_render(CLI::App& app, const GlobalOptions& global);
Command register_restore(CLI::App& app, const GlobalOptions& global);

//! Reads a .msh into a document; throws the project's errors.
MshDocument load_mesh(const std::string& path);

//! Parses --format: "msh41" -> 4, "msh22" -> 2.
int parse_format(const std::string& name);

//! Prints a message on stderr unless quiet ("quadlasso: warning: ...").
void warn(const GlobalOptions& global, const std::string& message);

//! Formats a number for tables: fixed with `digits` decimals.
std::string num(double v, int digits = 3);

}  // namespace quadlasso::cli
