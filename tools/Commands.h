#pragma once

/// @file Commands.h
/// @brief Each subcommand of the `scanvdb` executable registers itself on the top-level app.
///
/// A subcommand parses its options into a plain struct and, when chosen, calls the library.
/// Errors propagate as exceptions to main(), which prints one line and returns EXIT_FAILURE.

#include <CLI/CLI.hpp>

namespace scanvdb::cli {

void addConvertCommand(CLI::App& app);
void addGifCommand(CLI::App& app);
void addMergeCommand(CLI::App& app);
void addInfoCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addViewCommand(CLI::App& app);

} // namespace scanvdb::cli
