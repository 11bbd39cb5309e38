# Tests of the vehicle-motion layer: the rig, the kinematics, BODY.csv, fusion, dead reckoning and
# trajectory scoring.
rave_add_test(motion_test
  SOURCES kinematics_test.cpp body_csv_test.cpp fusion_test.cpp dead_reckoning_test.cpp
          trajectory_test.cpp rig_model_test.cpp body_filter_test.cpp detection_fusion_test.cpp
          mounting_calibration_test.cpp heading_aid_test.cpp nelder_mead_test.cpp
  LIBRARIES rave::core)
# The simplex search is internal to the motion layer; its test reads the header there.
target_include_directories(motion_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src/motion)
