# libspine/discovery: candidate model extensions (one file each in
# effects/, registered in effect_library.cc) and the held-out search.
target_sources(libspine PRIVATE
  effect_library.cc
  effects/preload_stiffening.cc
  effects/apex_concentration.cc
  effects/sagittal_stiffness.cc
  effects/mobile_pelvis.cc
  effects/nonlinear_spring.cc
  effects/scapular_marker_sliding.cc
  cohort_fit.cc
  cohort_discover.cc
  patient_pooling.cc
  variant_model.cc
  combined_observables.cc
  all_observables_fit.cc
  discover.cc
)
