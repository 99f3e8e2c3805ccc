// bigrasp: one binary, subcommands. Errors from bad input are reported as one line on stderr with a
// non-zero exit; nothing else is caught here.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/error.h"
#include "core/version.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"bigrasp: bimanual grasp databases for two-armed robots (Vahrenkamp et al., 2011)"};
  app.set_version_flag("--version", "bigrasp " + bigrasp::Version() + " (" + bigrasp::GitSha() + ")");
  app.require_subcommand(1);
  bigrasp::tools::RegisterCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    bigrasp::tools::RunSelected();
  } catch (const bigrasp::Error& e) {
    std::cerr << "bigrasp: error: " << e.what() << "\n";
    return 1;
  } catch (const bigrasp::InternalError& e) {
    std::cerr << "bigrasp: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "bigrasp: error: " << e.what() << "\n";
    return 2;
  }
  return bigrasp::tools::ExitCode();
}
