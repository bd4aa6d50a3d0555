# libspine/pipeline: the steps as library calls and the batch runner.
target_sources(libspine PRIVATE
  steps.cc
  trial_frame.cc
  avatar_step.cc
  score_step.cc
  phantom_step.cc
  render_step.cc
  manifest.cc
  content_hash.cc
  patient_chain.cc
  cohort_discover_step.cc
  cohort_report.cc
  batch_runner.cc
)
