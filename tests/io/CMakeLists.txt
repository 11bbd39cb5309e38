# The data set readers (RadarScenes, nuScenes, PCD), rigs and patterns, on small files written in
# the data sets' own layouts by dataset_files.cpp.
add_library(rave_test_dataset_files STATIC dataset_files.cpp)
target_link_libraries(rave_test_dataset_files PUBLIC rave::core PRIVATE HDF5::HDF5)
target_compile_features(rave_test_dataset_files PUBLIC cxx_std_20)
target_include_directories(rave_test_dataset_files PUBLIC "${PROJECT_SOURCE_DIR}")  # tests/harness
rave_set_warnings(rave_test_dataset_files)

# The readers on those files, and (shared_sequences_test.cpp) against the shared recorded
# sequences or the committed excerpts, through the CLI.
rave_add_test(io_test
  SOURCES radarscenes_test.cpp nuscenes_test.cpp pcd_test.cpp rig_layout_test.cpp
          sequence_pattern_test.cpp shared_sequences_test.cpp
  LIBRARIES rave_test_dataset_files tomlplusplus::tomlplusplus)
target_compile_definitions(io_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>")
add_dependencies(io_test rave)
