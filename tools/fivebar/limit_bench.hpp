#pragma once

#include <filesystem>

namespace fivebar::cli {

/// `fivebar bench limit`: for thesis moves 1-4 on DexTAR (move 4 among the obstacles of
/// deploy/obstacles/move4.yaml), the time-optimal planner's duration beside an independent
/// estimate of the physical limit (fivebar/collocation/collocation.hpp): on the planner's own path
/// (a check of the parameterization) and on a free path from the same start to the same goal
/// configuration (the gap of the path search). Prints a markdown table and writes it to
/// `out_dir`/limit.md.
void run_limit_bench(const std::filesystem::path& out_dir, const std::filesystem::path& deploy_dir);

}  // namespace fivebar::cli
