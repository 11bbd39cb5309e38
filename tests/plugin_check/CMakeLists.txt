# rave plugin-check over every in-tree plugin library (each must pass), and over deliberately
# broken plugins that it must catch with the right check named. The broken plugins are built into
# a test-only folder, never into the build's plugin folder, so no pipeline ever loads them.
set(broken_dir "${CMAKE_CURRENT_BINARY_DIR}/broken")

function(rave_broken_plugin name)
  set(target rave_broken_${name})
  add_library(${target} MODULE broken/${name}.cpp)
  target_link_libraries(${target} PRIVATE rave::sdk)
  target_compile_features(${target} PRIVATE cxx_std_20)
  rave_set_warnings(${target})
  rave_plugin_properties(${target})
  target_compile_options(${target} PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})  # tests/CMakeLists.txt
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME "rave_broken_${name}" LIBRARY_OUTPUT_DIRECTORY "${broken_dir}")
endfunction()

# name -> the check that must fail
set(broken_plugins
  wrong_abi abi-version
  missing_entry entry-symbol
  returns_nan finite-output
  ignores_seed determinism
  not_thread_safe thread-safety)

list(LENGTH broken_plugins length)
math(EXPR last "${length} - 1")
foreach(i RANGE 0 ${last} 2)
  math(EXPR j "${i} + 1")
  list(GET broken_plugins ${i} name)
  list(GET broken_plugins ${j} check)
  rave_broken_plugin(${name})
  add_test(NAME plugin_check.catches_${name}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.sh" $<TARGET_FILE:rave>
            $<TARGET_FILE:rave_broken_${name}> "${check}")
  set_tests_properties(plugin_check.catches_${name} PROPERTIES LABELS plugin_check TIMEOUT 300)
endforeach()

# A library built as for ABI 1.0 (1.0 descriptors, 1.0 fields only): it must load, pass every
# check (the 1.1 ones see that it announces nothing) and be refused a linear model.
add_library(rave_abi_1_0 MODULE abi_1_0.cpp)
target_link_libraries(rave_abi_1_0 PRIVATE rave::abi Eigen3::Eigen)
target_compile_features(rave_abi_1_0 PRIVATE cxx_std_20)
rave_set_warnings(rave_abi_1_0)
target_compile_options(rave_abi_1_0 PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})
set_target_properties(rave_abi_1_0 PROPERTIES
  OUTPUT_NAME "rave_abi_1_0" LIBRARY_OUTPUT_DIRECTORY "${broken_dir}")
add_test(NAME plugin_check.abi_1_0 COMMAND rave plugin-check $<TARGET_FILE:rave_abi_1_0>)
set_tests_properties(plugin_check.abi_1_0 PROPERTIES LABELS plugin_check TIMEOUT 600)

# Every plugin library of this tree.
get_property(plugin_targets GLOBAL PROPERTY RAVE_PLUGIN_TARGETS)
foreach(target IN LISTS plugin_targets)
  string(REGEX REPLACE "^rave_plugin_" "" name "${target}")
  add_test(NAME plugin_check.${name} COMMAND rave plugin-check $<TARGET_FILE:${target}>)
  set_tests_properties(plugin_check.${name} PROPERTIES LABELS plugin_check TIMEOUT 600)
endforeach()

# The loader's messages for the same broken libraries.
rave_add_test(plugin_loader_test SOURCES plugin_loader_test.cpp LIBRARIES rave::core)
target_compile_definitions(plugin_loader_test PRIVATE RAVE_BROKEN_PLUGIN_DIR="${broken_dir}")
add_dependencies(plugin_loader_test rave_broken_wrong_abi rave_broken_missing_entry
                 rave_broken_returns_nan rave_abi_1_0)
