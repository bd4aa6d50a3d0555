# libspine/io: the top boundary of the library: readers of outside data
# (patient folders, TRC trials, data tables, avatar files) and the writers of
# every domain's results (JSON, CSV, Markdown). Includes every domain below.
target_sources(libspine PRIVATE
  internal/json_reader.cc
  internal/plausible_values.cc
  internal/result_envelope.cc
  tables.cc
  trc.cc
  marker_trial_stream.cc
  patient_json.cc
  bending_report_json.cc
  personalisation_report.cc
  sensitivity_report.cc
  phantom_json.cc
  phantom_scan_json.cc
  bend_result_poses.cc
  discovery_report.cc
  avatar_file.cc
  ik_report.cc
  score_report.cc
)
