// The amc-monitor commands, each the shell of one tool around the plain
// classes of components/monitor (src/commands/<name>_command.cpp). Each
// takes the command's own argv (argv[0] is the command's name) and returns
// the process's exit status; DDS refusing an entity throws.
#pragma once

namespace amc::monitor {

int summary_command(int argc, const char* const* argv);  // status lines and the run's summary
int list_command(int argc, const char* const* argv);     // what discovery shows of the domain
int hz_command(int argc, const char* const* argv);       // a topic's rate
int echo_command(int argc, const char* const* argv);     // a topic's samples as JSON
int status_command(int argc, const char* const* argv);   // the live dashboard
int record_command(int argc, const char* const* argv);   // samples to a file as CDR
int play_command(int argc, const char* const* argv);     // a recording back onto the bus
int convert_command(int argc, const char* const* argv);  // a recording into the other format (AMC's, MCAP)
int serve_command(int argc, const char* const* argv);    // a Foxglove WebSocket server of the topics and views

}  // namespace amc::monitor
