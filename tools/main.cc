// bigrasp: one binary, subcommands. Errors from bad input are reported as one line on stderr with a
// non-zero exit; nothing else is caught here.
#include <CLI/CLI.hpp>

#include <csignal>
#include <iostream>

#include "core/error.h"
#include "core/version.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  // A file size limit (`ulimit -f`, RLIMIT_FSIZE) kills a process with SIGXFSZ by default; ignored,
  // the write fails with EFBIG instead and the command reports it like a full disk (one line,
  // exit 1, the database intact: docs/database.md, "Disk full").
  std::signal(SIGXFSZ, SIG_IGN);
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
