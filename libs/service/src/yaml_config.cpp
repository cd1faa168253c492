#include "fivebar/service/yaml_config.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <sstream>

#include "fivebar/yaml/duplicate_keys.hpp"

namespace fivebar::service {

std::string YamlConfig::to_config(const CLI::App* app, bool default_also,
                                  bool /*write_description*/, std::string /*prefix*/) const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const CLI::Option* option : app->get_options()) {
    if (option->get_lnames().empty() || !option->get_configurable()) continue;
    const std::string name = option->get_lnames().front();
    if (name == "help" || name == "config" || name == "version") continue;
    std::vector<std::string> values = option->reduced_results();
    if (values.empty() && default_also && !option->get_default_str().empty()) {
      values = {option->get_default_str()};
    }
    if (values.empty()) continue;
    out << YAML::Key << name << YAML::Value;
    if (values.size() == 1) {
      out << values.front();
    } else {
      out << YAML::Flow << values;
    }
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::vector<CLI::ConfigItem> config_items_from_yaml(const std::string& text,
                                                    const std::string& source) {
  const auto error_at = [&](int line, const std::string& what) {
    return CLI::ConversionError(source + ":" + std::to_string(line) + ": " + what);
  };
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw error_at(error.mark.line + 1, error.msg);
  }
  if (const auto duplicate = yaml::find_duplicate_key(root)) {
    throw CLI::ConversionError(duplicate->describe(source));
  }
  std::vector<CLI::ConfigItem> parsed;
  if (root.IsNull()) return parsed;
  if (!root.IsMap()) throw error_at(root.Mark().line + 1, "the document must be a mapping");
  for (const auto& entry : root) {
    CLI::ConfigItem item;
    item.name = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    if (value.IsScalar()) {
      item.inputs = {value.Scalar()};
    } else if (value.IsSequence()) {
      for (const auto& element : value) {
        if (!element.IsScalar()) {
          throw error_at(element.Mark().line + 1,
                         item.name + ": list entries must be plain values");
        }
        item.inputs.push_back(element.Scalar());
      }
    } else {
      throw error_at(value.Mark().line + 1, item.name + ": must be a value or a list of values");
    }
    parsed.push_back(std::move(item));
  }
  return parsed;
}

std::vector<CLI::ConfigItem> YamlConfig::from_config(std::istream& input) const {
  std::stringstream text;
  text << input.rdbuf();
  const bool named = config_option_ != nullptr && config_option_->count() == 1;
  return config_items_from_yaml(text.str(),
                                named ? config_option_->as<std::string>() : "config file");
}

void add_config_option(CLI::App& app) {
  const CLI::Option* option =
      app.set_config("--config", "", "YAML file of options (keys are long option names)");
  app.config_formatter(std::make_shared<YamlConfig>(option));
  app.allow_config_extras(CLI::config_extras_mode::error);
}

}  // namespace fivebar::service
