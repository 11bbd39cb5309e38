include(GoogleTest)

# rave_add_test(<name> SOURCES <files...> [LIBRARIES <targets...>] [LABELS <labels...>])
# One executable per unit (<unit>_test.cpp), its TEST()s registered with ctest one by one.
# LABELS: "accuracy" for the regression accuracy suite (ctest -L accuracy).
function(rave_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE
    RAVE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    RAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")
  rave_set_warnings(${name})
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

# Each folder with a CMakeLists.txt groups the tests of one part of the pipeline.
file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "*")
list(SORT test_dirs)
foreach(dir IN LISTS test_dirs)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
