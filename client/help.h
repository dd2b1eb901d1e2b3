// The text of `hxdem --help` and `hxdem COMMAND --help`.
#pragma once

#include <string>

namespace hxdem::cli {

// `topic` empty: the overview (commands, global options, exit codes).
// REQUIRES: topic is empty or a command name accepted by ParseCommandLine.
std::string HelpText(const std::string& topic);

}  // namespace hxdem::cli
