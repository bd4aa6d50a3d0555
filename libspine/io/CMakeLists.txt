# libspine/io: the top boundary of the library: readers of outside data
# (patient folders, TRC and C3D trials, data tables, avatar files) and the
# writers of every domain's results (JSON, CSV, Markdown). Includes every
# domain below.
target_sources(libspine PRIVATE
  internal/c3d_numbers.cc
  internal/json_reader.cc
  internal/plausible_values.cc
  internal/result_envelope.cc
  tables.cc
  trc.cc
  marker_trial_stream.cc
  c3d.cc
  marker_trial_file.cc
  trial_info.cc
  trial_convert.cc
  trial_frame_files.cc
  patient_json.cc
  bending_report_json.cc
  personalisation_report.cc
  sensitivity_report.cc
  phantom_json.cc
  phantom_scan_json.cc
  bend_result_poses.cc
  discovery_report.cc
  cohort_discovery_report.cc
  avatar_file.cc
  ik_report.cc
  score_report.cc
)
