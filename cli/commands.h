#pragma once
#include <CLI/CLI.hpp>
#include <functional>

#include "generator/core/errors.h"

namespace masonry::cli {

/// Registers `masonry fit` on the app; returns the subcommand.
CLI::App* add_fit_command(CLI::App& app, int& exit_code);
/// Registers `masonry form`.
CLI::App* add_form_command(CLI::App& app, int& exit_code);
/// Registers `masonry blocks`.
CLI::App* add_blocks_command(CLI::App& app, int& exit_code);
/// Registers `masonry run`.
CLI::App* add_run_command(CLI::App& app, int& exit_code);
/// Registers `masonry verify`.
CLI::App* add_verify_command(CLI::App& app, int& exit_code);
/// Registers `masonry view`.
CLI::App* add_view_command(CLI::App& app, int& exit_code);
/// Registers `masonry sweep`.
CLI::App* add_sweep_command(CLI::App& app, int& exit_code);
/// Registers `masonry simulate`.
CLI::App* add_simulate_command(CLI::App& app, int& exit_code);

/// Runs a command body and maps exceptions (InvalidInput 3, IoError 4, SolverError 5, other 1) to the documented exit codes (one-line message).
int guarded(const std::function<int()>& body);

}  // namespace masonry::cli
