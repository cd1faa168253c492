// `fivebar workspace` and `fivebar path`: the joint-space map, its exports, areas and paths.
#pragma once

#include <string>

#include "fivebar/cli_support.hpp"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/workspace/area.hpp"
#include "fivebar/workspace/joint_map.hpp"
#include "fivebar/workspace/singularity_loci.hpp"

namespace fivebar::cli {

/// Options of `fivebar workspace`.
struct WorkspaceOptions {
  CommonOptions common;
  double resolution_deg = 1.0;  ///< joint-space map resolution [deg]
  std::string obstacles;        ///< obstacle YAML file, empty for none
  std::string export_map;       ///< write the map JSON here
  std::string export_loci;      ///< write the singularity loci JSON here
  std::string png;              ///< draw the workspace picture (workspace_figure) here
  bool area = false;            ///< print the Cartesian workspace areas
  double area_step_mm = 1.0;    ///< Cartesian sampling step for areas [mm]
  unsigned threads = 0;         ///< 0: one per core
  bool quiet = false;           ///< no progress bar
};

/// Everything a picture of the workspace needs: the map (cells with state, reason and working
/// mode), the obstacles, the singularity loci (joint and Cartesian polylines) and the Cartesian
/// coverage per working mode.
struct WorkspaceScene {
  kinematics::FiveBar five_bar;
  workspace::ObstacleSet obstacles;
  workspace::JointMap map;
  workspace::SingularityLoci loci;  ///< empty unless asked for
  workspace::Coverage coverage;     ///< empty unless asked for
};

/// What build_workspace_scene computes beyond the map.
struct SceneParts {
  bool loci = false;
  bool coverage = false;
};

/// Loads the robot and obstacles, builds the map (progress bar on stderr for grids finer than
/// 1 deg) and what `parts` asks for. Throws UsageError on bad options.
WorkspaceScene build_workspace_scene(const WorkspaceOptions& options, SceneParts parts);

}  // namespace fivebar::cli
