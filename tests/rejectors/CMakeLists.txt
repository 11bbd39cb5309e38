# Outlier rejectors: the generic sampling loop, each rejector's logic linked in directly (the
# plugin's own compiled sources, rave::plugin_<name>, shared with its module), and the built
# plugin modules through the C ABI (dlopen from RAVE_BUILD_PLUGIN_DIR).
set(rejector_logic rave::plugin_ransac rave::plugin_mlesac rave::plugin_gnc rave::plugin_none)

rave_add_test(rejectors_test SOURCES sampling_test.cpp rejectors_test.cpp rejectors_abi_test.cpp
  LIBRARIES ${rejector_logic} rave::plugin_client rave::synthetic ${CMAKE_DL_LIBS})
foreach(plugin ransac mlesac gnc none)
  add_dependencies(rejectors_test rave_plugin_${plugin})
endforeach()

rave_add_test(rejectors_accuracy_test SOURCES rejectors_accuracy_test.cpp
  LIBRARIES ${rejector_logic} rave::plugin_client rave::synthetic LABELS accuracy)

