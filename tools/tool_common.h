#pragma once
// Shared exit-code conventions of the libspine tools.
#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace spine::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< ran, but the result is not usable
inline constexpr int kExitBadInput = 2;  ///< bad flags or bad input data

/// Parses the command line, records it for the provenance of the results
/// (SetCommandLine) and makes --version print VersionLine. Returns the exit code when the tool must
/// stop now (0 after --help or --version, kExitBadInput for bad flags, with CLI11's message
/// printed), nullopt when it should go on.
std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv);

/// Adds --overwrite to `app` (or a subcommand): replace an output that is not
/// the tool's own; never an input (docs/outputs.md).
CLI::Option* AddOverwriteFlag(CLI::App& app, bool* overwrite);

/// Runs `body`, mapping InputError and CLI errors to exit 2 with the message
/// on stderr prefixed by `tool`, other exceptions to exit 1.
int RunTool(const std::string& tool, const std::function<int()>& body);

}  // namespace spine::tools
