#pragma once

#include <functional>

namespace fivebar::workspace {

/// Progress of a long computation: fraction done in [0, 1], called on the calling thread only.
using ProgressCallback = std::function<void(double fraction)>;

/// Runs body(row) for every row in [0, rows) on `threads` threads (0: the machine's cores).
/// Rows are handed out one at a time; body must write only what belongs to its row, so the result
/// does not depend on the thread count. Progress, if given, is reported after each row the calling
/// thread finishes and once at the end. The first exception a row throws is rethrown.
void parallel_rows(int rows, unsigned threads, const std::function<void(int row)>& body,
                   const ProgressCallback& progress = {});

}  // namespace fivebar::workspace
