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

  cli::Context context{"build/bin/obspace"};
  for (int k = 1; k < argc; ++k)
    context.command += std::string(" ") + argv[k];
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
