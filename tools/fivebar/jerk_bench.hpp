#pragma once

#include <filesystem>

namespace fivebar::cli {

/// `fivebar bench jerk`: time-optimal durations of DexTAR's thesis moves 1-4 (move 4 among the
/// obstacles of deploy/obstacles/move4.yaml) and of `random_moves` seeded random moves between
/// free configurations, without a jerk bound and with the robot's max_jerk, side by side, with
/// the planning times; of each difference, what the ramps from and to rest cost to first order
/// (a / j) and what is beyond them. Prints a markdown table and writes it to `out_dir`/jerk.md.
void run_jerk_bench(const std::filesystem::path& out_dir, const std::filesystem::path& deploy_dir,
                    int random_moves);

}  // namespace fivebar::cli
