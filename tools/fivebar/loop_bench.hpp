// `fivebar bench loop`: the control loop's timing, measured side by side with a bare loop.
#pragma once

namespace fivebar::cli {

/// Runs for `seconds`, at once on two threads with the same real-time settings: the execd loop
/// body (libs/execution: supervisor, computed torque and simulated plant at 1 kHz, executing a
/// looping move, its reports drained by this thread) and a bare clock_nanosleep loop at the same
/// period; prints lateness p50/p99/max, overruns and body times of both. UsageError unless
/// seconds is in [1, 3600].
void run_loop_bench(double seconds);

}  // namespace fivebar::cli
