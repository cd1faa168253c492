#pragma once

#include <CLI/CLI.hpp>

namespace fivebar::service {

/// CLI11 configuration reader for YAML files: `--config FILE` takes a mapping whose keys are the
/// long option names (`domain: 3`, `robot: [dextar, rp5ah]`); options on the command line win.
/// Unknown keys are errors, as are values that are mappings nested deeper than one level.
class YamlConfig : public CLI::Config {
 public:
  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;
};

/// Adds `--config FILE` (YAML) to an app.
void add_config_option(CLI::App& app);

}  // namespace fivebar::service
