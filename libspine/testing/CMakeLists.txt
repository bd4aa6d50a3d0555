# libspine/testing: code for tests and benchmarks only, in its own static
# library (never installed, never linked by the tools): the Simbody
# Assembler peer of the marker IK, synthetic avatar motion with known
# truth, long trials made of a real one. It may include every layer of
# libspine.
add_library(libspine_testing STATIC
  assembler_ik.cc
  synthetic_motion.cc
  long_trial.cc
)
target_link_libraries(libspine_testing
  PUBLIC libspine
  PRIVATE ${Simbody_LIBRARIES} libspine_warnings)
target_include_directories(libspine_testing SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
