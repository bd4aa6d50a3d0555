// spine-trial info TRIAL [--json]
// spine-trial convert IN OUT [--units mm|m] [--axes x,-z,y] [--overwrite]
// What a marker trial file (TRC or C3D) holds, and its conversion to TRC
// (or C3D) with other units or axes. See docs/formats.md.
#include <CLI/CLI.hpp>

#include <iostream>

#include "io/trial_convert.h"
#include "io/trial_info.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{"Describe or convert a marker trial file (TRC or C3D)."};
  app.require_subcommand(1);

  CLI::App* info = app.add_subcommand(
      "info", "Markers, frames, rate, units, frame range, format, gaps per marker, warnings");
  std::string info_path;
  bool json = false;
  info->add_option("trial", info_path, "Marker trial (.trc or .c3d)")->required();
  info->add_flag("--json", json, "Print JSON instead of text");

  CLI::App* convert = app.add_subcommand(
      "convert", "Write a trial as TRC (or C3D, by OUT's extension) in other units or axes");
  std::string in_path, out_path, units, axes = "x,y,z";
  convert->add_option("in", in_path, "Marker trial read (.trc or .c3d)")->required();
  convert->add_option("out", out_path, "File written (.trc or .c3d), whole or not at all")
      ->required();
  convert
      ->add_option("--units", units,
                   "Units of the output: mm or m (default: the input's; mm for cm)")
      ->check(CLI::IsMember({"mm", "m"}));
  convert->add_option("--axes", axes,
                      "Output axes as signed input axes, e.g. x,-z,y: output X = input x, "
                      "output Y = -input z, output Z = input y (default x,y,z)");
  spine::OutputPolicy policy;
  policy.tool = "spine-trial";
  policy.flag = "OUT";
  spine::tools::AddOverwriteFlag(*convert, &policy.overwrite);

  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-trial", [&]() {
    if (info->parsed()) {
      const spine::TrialInfo trial = spine::ReadTrialInfo(info_path);
      std::cout << (json ? spine::TrialInfoJson(trial) : spine::TrialInfoText(trial));
      return spine::tools::kExitOk;
    }
    spine::TrialConvertOptions options;
    options.axes = spine::ParseAxisMap(axes);
    if (!units.empty()) {
      options.units = units == "m" ? spine::TrcUnits::kMetres : spine::TrcUnits::kMillimetres;
    }
    const spine::TrialConvertResult r =
        spine::ConvertMarkerTrial(in_path, out_path, options, policy);
    for (const std::string& w : r.warnings) std::cerr << "spine-trial: warning: " << w << "\n";
    std::cerr << "spine-trial: " << r.num_markers << " markers, " << r.num_frames
              << " frames written to " << out_path << " ("
              << spine::MarkerTrialFormatName(r.output_format) << ", " << r.output_units
              << ", axes " << spine::AxisMapText(options.axes) << ")\n";
    return spine::tools::kExitOk;
  });
}
