# Tests of the vehicle-motion layer: the rig, the kinematics, BODY.csv, fusion, dead reckoning and
# trajectory scoring.
foreach(unit kinematics body_csv fusion dead_reckoning trajectory)
  rave_add_test(${unit}_test SOURCES ${unit}_test.cpp LIBRARIES rave::core)
endforeach()
