#pragma once

// The IDL texts of the contract as Foxglove channel schemas (schemaEncoding omgidl): one
// self-contained text per file of idl/, its #include lines replaced by the included files,
// generated at build time (libs/foxglove/inline_idl.cmake).

#include <string_view>

namespace fivebar::foxglove {

/// One struct of the contract and the text that defines it.
struct IdlSchema {
  std::string_view type_name;  ///< e.g. fivebar::JointState
  std::string_view text;       ///< the inlined IDL of the file that declares it
};

/// The schema text of a struct of the contract, empty when there is no such struct.
std::string_view idl_schema(std::string_view type_name) noexcept;

}  // namespace fivebar::foxglove
