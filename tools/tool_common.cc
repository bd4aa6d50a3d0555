#include "tool_common.h"

#include <filesystem>
#include <iostream>

#include "core/error.h"
#include "core/provenance.h"

namespace spine::tools {

std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  const std::string tool =
      argc > 0 ? std::filesystem::path(argv[0]).filename().string() : std::string("libspine");
  app.set_version_flag("--version", VersionLine(tool));
  SetCommandLine(tool, argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  return std::nullopt;
}

CLI::Option* AddOverwriteFlag(CLI::App& app, bool* overwrite) {
  return app.add_flag("--overwrite", *overwrite,
                      "Replace an existing output that this tool did not write (a non-empty "
                      "folder, an existing file); never an input of the run, never a device");
}

int RunTool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << tool << ": failed: " << EscapeControlCharacters(e.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace spine::tools
