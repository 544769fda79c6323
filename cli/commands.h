#pragma once
#include <CLI/CLI.hpp>

namespace masonry::cli {

/// Registers `masonry fit` on the app; returns the subcommand.
CLI::App* add_fit_command(CLI::App& app, int& exit_code);

}  // namespace masonry::cli
