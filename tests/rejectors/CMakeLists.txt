# Outlier rejectors: the generic sampling loop, each rejector's logic linked in directly (one
# static library, compiled once for both tests that call it), and the built plugin modules
# through the C ABI (dlopen from RAVE_BUILD_PLUGIN_DIR).
add_library(rave_test_rejector_logic STATIC
  "${PROJECT_SOURCE_DIR}/plugins/ransac/ransac.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/mlesac/mlesac.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/gnc/gnc.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/none/none.cpp")
target_link_libraries(rave_test_rejector_logic PUBLIC rave::sdk)
target_include_directories(rave_test_rejector_logic PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(rave_test_rejector_logic PUBLIC cxx_std_20)
rave_set_warnings(rave_test_rejector_logic)

rave_add_test(sampling_test SOURCES sampling_test.cpp LIBRARIES rave::sdk)

rave_add_test(rejectors_test SOURCES rejectors_test.cpp
  LIBRARIES rave_test_rejector_logic rave::plugin_client rave::synthetic)

rave_add_test(rejectors_accuracy_test SOURCES rejectors_accuracy_test.cpp
  LIBRARIES rave_test_rejector_logic rave::plugin_client rave::synthetic LABELS accuracy)

rave_add_test(rejectors_abi_test SOURCES rejectors_abi_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic ${CMAKE_DL_LIBS})
foreach(plugin ransac mlesac gnc none)
  add_dependencies(rejectors_abi_test rave_plugin_${plugin})
endforeach()
