#include "fivebar/dds/domain.hpp"

#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "fivebar/dds/error.hpp"

namespace fivebar::dds {
namespace {

/// Cyclone accepts a comma-separated list of file:// URIs and inline XML.
void check_uri_files(std::string_view uri) {
  constexpr std::string_view kFile = "file://";
  std::size_t start = 0;
  while (start <= uri.size()) {
    std::size_t end = uri.find(',', start);
    if (end == std::string_view::npos) end = uri.size();
    std::string_view item = uri.substr(start, end - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item.starts_with(kFile)) {
      const std::filesystem::path path{std::string(item.substr(kFile.size()))};
      if (!std::filesystem::is_regular_file(path)) {
        throw UsageError("CYCLONEDDS_URI names " + path.string() +
                         ", which is not a readable file");
      }
    }
    start = end + 1;
  }
}

/// CYCLONEDDS_URI=file://DIR/cyclonedds.xml (absolute), the config `fivebar security add` wrote
/// for the identity in DIR. Cyclone reads the variable when it creates a domain: before the first
/// participant of the process.
void use_security_identity(const std::string& identity_dir) {
  std::error_code error;
  const std::filesystem::path config =
      std::filesystem::absolute(identity_dir, error).lexically_normal() / "cyclonedds.xml";
  if (error || !std::filesystem::is_regular_file(config)) {
    throw UsageError("--security " + identity_dir + ": no cyclonedds.xml there (give a lab " +
                     "identity's directory, LAB/identities/NAME, made by `fivebar security add`)");
  }
  ::setenv("CYCLONEDDS_URI", ("file://" + config.string()).c_str(), 1);
}

}  // namespace

void DomainConfig::validate() const {
  if (domain_id > kMaxDomainId) {
    throw UsageError("DDS domain id must be in [0, " + std::to_string(kMaxDomainId) + "], got " +
                     std::to_string(domain_id));
  }
  check_uri_files(config_uri);
}

std::string DomainConfig::describe() const {
  return "domain " + std::to_string(domain_id) + ", CYCLONEDDS_URI=" +
         (config_uri.empty() ? std::string("(unset: Cyclone defaults)") : config_uri);
}

DomainConfig DomainConfig::from_environment(std::optional<long> domain_flag,
                                            const std::string& security_identity) {
  DomainConfig config;
  const long id = domain_flag.value_or(0);
  if (id < 0 || id > static_cast<long>(kMaxDomainId)) {
    throw UsageError("DDS domain id must be in [0, " + std::to_string(kMaxDomainId) + "], got " +
                     std::to_string(id));
  }
  config.domain_id = static_cast<dds_domainid_t>(id);
  if (!security_identity.empty()) use_security_identity(security_identity);
  if (const char* uri = std::getenv("CYCLONEDDS_URI")) config.config_uri = uri;
  config.validate();
  return config;
}

}  // namespace fivebar::dds
