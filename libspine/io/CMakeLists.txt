# libspine/io: sources of the io domain.
target_sources(libspine PRIVATE
  csv.cc
  tables.cc
  patient_json.cc
  bending_report_json.cc
  output_dir.cc
  personalisation_report.cc
  sensitivity_report.cc
  phantom_json.cc
  phantom_scan_json.cc
  bend_result_poses.cc
  json_fields.cc
  discovery_report.cc
)
