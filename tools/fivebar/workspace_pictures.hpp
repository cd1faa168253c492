// Pictures of the workspace (thesis figures 21, 36, 37, 44, 67): the joint-space map and the
// Cartesian workspace, drawn on plot::Axes so that callers can add paths on top.
#pragma once

#include <filesystem>
#include <optional>

#include "fivebar/plot/figure.hpp"
#include "fivebar/workspace_commands.hpp"

namespace fivebar::cli {

/// Colour of a working mode in every picture.
plot::Color mode_color(model::WorkingMode mode);

/// Colour of one map cell: its mode's colour when free, lighter when restricted, and for blocked
/// cells the colour of the reason (interference, disassembled, mode not allowed, obstacle).
plot::Color cell_color(const workspace::Cell& cell);

/// The joint-space map over the principal turn, q1 on x and q3 on y in degrees, with the
/// singularity loci of `scene` (type 1 dashed grey, type 2 red) and a legend outside the plot.
/// Joint paths drawn on top afterwards must be in degrees on [-180, 180].
void draw_joint_map(plot::Axes& axes, const WorkspaceScene& scene);

/// The Cartesian workspace in mm: where `mode` reaches (free cells in its colour, restricted ones
/// lighter), or with no mode where any mode does (total workspace, with mode changes); obstacles
/// drawn as shapes, the base and the motors marked. Needs scene.coverage.
void draw_cartesian_workspace(plot::Axes& axes, const WorkspaceScene& scene,
                              std::optional<model::WorkingMode> mode);

/// `fivebar workspace --png`: joint-space map, total Cartesian workspace and one panel per
/// working mode. Needs scene.loci and scene.coverage.
plot::Figure workspace_figure(const WorkspaceScene& scene);

/// Width and height of workspace_figure [px].
inline constexpr int kWorkspaceFigureWidth = 1800;
inline constexpr int kWorkspaceFigureHeight = 1260;

/// Writes a figure as PNG through a temporary file beside `path`, so a failed write leaves
/// nothing behind. Throws UsageError naming the file.
void save_figure(const plot::Figure& figure, const std::filesystem::path& path);

/// Throws UsageError unless a file can be created at `path` (its directory exists, the path is
/// not a directory): checked before the long computations.
void check_output_path(const std::filesystem::path& path, const char* option);

}  // namespace fivebar::cli
