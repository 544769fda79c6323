// masonry: command-line entry. Exit codes: see generator/core/errors.h, cli/guarded.cpp and README.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.h"
#include "generator/core/errors.h"

#ifndef MASONRY_VERSION
#define MASONRY_VERSION "0.0.0"
#endif

int main(int argc, char** argv) {
  CLI::App app{"masonry: self-supporting unreinforced masonry from a target surface (Panozzo et al. 2013)"};
  app.set_version_flag("--version", std::string("masonry ") + MASONRY_VERSION);
  app.require_subcommand(1);
  int exit_code = masonry::kExitOk;
  masonry::cli::add_form_command(app, exit_code);
  masonry::cli::add_fit_command(app, exit_code);
  masonry::cli::add_blocks_command(app, exit_code);
  masonry::cli::add_simulate_command(app, exit_code);
  masonry::cli::add_verify_command(app, exit_code);
  masonry::cli::add_run_command(app, exit_code);
  masonry::cli::add_sweep_command(app, exit_code);
  masonry::cli::add_view_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return masonry::kExitUsage;
  }
  return exit_code;
}
