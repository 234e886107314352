// The amc-monitor commands, each the shell of one tool around the plain
// classes of components/monitor: argv without the program and command names'
// own argv[0] handling is the command's (argv[0] is "amc-monitor COMMAND").
// Each returns the process's exit status.
#pragma once

namespace amc::monitor {

int summary_command(int argc, const char* const* argv);

}  // namespace amc::monitor
