#pragma once

#include <CLI/CLI.hpp>

namespace fivebar::service {

/// CLI11 configuration reader for YAML files: `--config FILE` takes a mapping whose keys are the
/// long option names (`domain: 3`, `robot: [dextar, rp5ah]`); options on the command line win.
/// Unknown keys are errors, as are values that are mappings nested deeper than one level.
/// A key given twice is an error too (yaml-cpp would keep the first silently).
class YamlConfig : public CLI::Config {
 public:
  /// `config_option`, when given, is the option naming the file read: errors name that file.
  explicit YamlConfig(const CLI::Option* config_option = nullptr) : config_option_(config_option) {}

  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;

 private:
  const CLI::Option* config_option_;
};

/// The option values of a YAML config text; throws CLI::ConversionError "source:line: what".
std::vector<CLI::ConfigItem> config_items_from_yaml(const std::string& text,
                                                    const std::string& source);

/// Adds `--config FILE` (YAML) to an app.
void add_config_option(CLI::App& app);

}  // namespace fivebar::service
