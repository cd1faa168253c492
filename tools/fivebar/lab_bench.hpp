#pragma once

#include <filesystem>

namespace fivebar::cli {

/// `fivebar bench lab`: runs the virtual lab's fault tests (tests/lab, the build's test_lab
/// program; root and `ip netns` needed) with FIVEBAR_LAB_CYCLES=`cycles`, gathers their
/// `LAB-FIGURE` lines and prints issue 20's figures per lab template as a markdown table: time to
/// recover per fault (median and max over the cycles), plan requests answered / failed / wrong per
/// 1000 (each plannerd killed and restarted `cycles` times under two clients' steady calls), joint
/// states lost in the log per second of fault, the plan round trip across the lab's bridge over
/// loopback's. Writes the table to `out_dir`/lab-figures.md and the raw lines beside it
/// (lab-figures.txt). Throws CommandFailed when a test failed (the table is written anyway).
void run_lab_bench(const std::filesystem::path& out_dir, const std::filesystem::path& lab_tests,
                   int cycles);

}  // namespace fivebar::cli
