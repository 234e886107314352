// A gain schedule and its GainSchedule message, both ways, written once: the
// MPC sends the first steps of each schedule over DDS when the RT loop runs
// on another host, and the robot side checks what arrives before it writes
// its local segment. Buffers are in the layout of
// shm::GainScheduleWriter::publish (gains nu x (nx+1) row-major per step,
// states nx per step).
#pragma once

#include <cstdint>
#include <string>

#include "amc/dds/types.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace amc::schedule_link {

// The steps of a schedule with step length step_s that cover its first
// send_s seconds (whole steps, rounding up), and at least two: the RT loop
// interpolates between step k and k+1.
std::uint32_t steps_to_send(double send_s, double step_s);

struct SentSchedule {
  std::uint64_t epoch = 0;        // the MPC process's run
  std::uint64_t measured_ns = 0;  // the measured state's stamp (robot clock): the message's stamp_ns
  double compute_s = 0;           // solve and hand-over on the MPC's host
  std::uint32_t max_steps = 0;    // send at most this many of meta.steps (0: all)
};

// The message of `meta`'s schedule; resizes the message's sequences only when
// the step count grows.
void to_message(const shm::ScheduleMeta& meta, const double* gains, const double* states, int nx, int nu,
                const SentSchedule& sent, msg::GainSchedule& m);

// Why a received message cannot be written into a segment of (nx, nu,
// capacity): another robot's dimensions, a step count of 0 or beyond the
// capacity, sequences of the wrong length, a step length that is not a
// positive finite number, a non-finite gain or state, sequence 0. Empty when
// it can.
std::string check(const msg::GainSchedule& m, int nx, int nu, std::uint32_t capacity);

// The schedule's meta data from a message check() passed.
shm::ScheduleMeta meta_of(const msg::GainSchedule& m);

}  // namespace amc::schedule_link
