#pragma once

/// @file ErrorReport.h
/// @brief The one line the CLI prints for a library error: library parameters become flags.
///
/// The library names its own parameters (scanvdb::ParameterError("eye", ...)); only the CLI
/// knows which flag sets each, so the table lives here, beside the flags.

#include <exception>
#include <string>

namespace scanvdb::cli {

/// The flag that sets library parameter @a parameter ("eye" -> "--eye"); the parameter itself
/// when no flag sets it.
std::string flagForParameter(const std::string& parameter);

/// The message for @a e, without the "scanvdb: " prefix: a ParameterError is named by its flag,
/// an OutputExistsError says how to overwrite, anything else is its what(); control characters
/// are written as \xNN, so that it is one printable line.
std::string describeError(const std::exception& e);

} // namespace scanvdb::cli
