# Tests of the vehicle-motion layer: the rig, the kinematics, BODY.csv, fusion, dead reckoning and
# trajectory scoring.
foreach(unit kinematics body_csv fusion dead_reckoning trajectory rig_model body_filter
    detection_fusion)
  rave_add_test(${unit}_test SOURCES ${unit}_test.cpp LIBRARIES rave::core)
endforeach()
