#pragma once

#include <filesystem>

namespace fivebar::cli {

/// `fivebar bench thesis`: plans thesis moves 1-4 with every method on DexTAR (move 4 among the
/// obstacles of deploy/obstacles/move4.yaml), writes one markdown table per move beside the
/// thesis's figures (DESIGN.md §4) into `out_dir`/thesis.md and prints it.
void run_thesis_bench(const std::filesystem::path& out_dir,
                      const std::filesystem::path& deploy_dir);

}  // namespace fivebar::cli
