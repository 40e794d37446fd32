// obspace: command-line front end. Results go to stdout, errors to stderr as one line. Each
// subcommand lives in its own cmd_<name>.cpp and registers its own options.

#include <iostream>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/version.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace {

int runApp(int argc, char** argv) {
  using namespace obspace;
  CLI::App app{"obspace: probabilistic obstacle spaces from few samples"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("obspace ") + kVersion);

  cli::Context context{"build/bin/obspace", {}};
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    context.args.push_back(arg);
    // Quoted for a POSIX shell where it would not survive as one word.
    const bool plain = !arg.empty() && arg.find_first_not_of(
                                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789-_.,:/=+@%") == std::string::npos;
    std::string quoted = "'";
    for (char c : arg)
      quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    context.command += " " + (plain ? arg : quoted + "'");
  }
  std::vector<cli::Subcommand> subcommands;
  for (const cli::AddFn add : cli::kSubcommands)
    subcommands.push_back(add(app, context));

  if (cli::unknownSubcommand(app, argc, argv))
    return 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "obspace: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  return cli::runParsed(subcommands);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace obspace;
  try {
    cli::startProcesses(argc, argv);  // MPI, when a launcher started this process
  } catch (const InvalidInput& e) {
    std::cerr << "obspace: error: " << e.what() << '\n';
    return 2;
  }
  cli::configureProcess();
  return cli::finishProcesses(runApp(argc, argv));
}
