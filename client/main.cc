// hxdem: the command-line client of the hxdem simulation service.
// Everything but the process boundary lives in RunCli (run.h).

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "client/run.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  hxdem::cli::ClientEnv env;
  env.server = std::getenv("HXDEM_SERVER");
  env.token = std::getenv("HXDEM_TOKEN");
  env.ca = std::getenv("HXDEM_CA");
  return hxdem::cli::RunCli(args, env, std::cout, std::cerr, isatty(STDOUT_FILENO) == 1);
}
