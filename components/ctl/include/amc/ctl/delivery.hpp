// amc-ctl's side of the conversations with a running system over DDS: a
// request to the component that handles it and, where there is one, its
// answer. Each returns amc-ctl's exit status (0 delivered, and for a task
// command accepted; 1 nobody listened or answered, or it was refused) after
// printing the outcome: the answer on stdout, a refusal or silence on stderr.
#pragma once

#include <chrono>

#include "amc/ctl/requests.hpp"
#include "amc/dds/participant.hpp"

namespace amc::ctl {

// A TaskCommand (with a fresh request id) to the supervisor, then its
// TaskResult for that id; a Push to the simulator, a ModeCommand to the RT
// loop (and whoever else reads mode commands), each acknowledged by its
// readers; or, for status, the heartbeats heard within `patience`.
// `patience` bounds each wait: for a reader to match, for the answer.
int deliver(dds::Participant& participant, const Request& request, std::chrono::milliseconds patience);

}  // namespace amc::ctl
