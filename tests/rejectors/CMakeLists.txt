# Outlier rejectors: the generic sampling loop, each rejector's logic compiled in directly, and
# the built plugin modules through the C ABI (dlopen from RAVE_BUILD_PLUGIN_DIR).
set(rejector_sources
  "${PROJECT_SOURCE_DIR}/plugins/ransac/ransac.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/mlesac/mlesac.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/gnc/gnc.cpp"
  "${PROJECT_SOURCE_DIR}/plugins/none/none.cpp")

rave_add_test(sampling_test SOURCES sampling_test.cpp LIBRARIES rave::sdk)

rave_add_test(rejectors_test SOURCES rejectors_test.cpp ${rejector_sources}
  LIBRARIES rave::synthetic)

rave_add_test(rejectors_accuracy_test SOURCES rejectors_accuracy_test.cpp ${rejector_sources}
  LIBRARIES rave::synthetic LABELS accuracy)

rave_add_test(rejectors_abi_test SOURCES rejectors_abi_test.cpp
  LIBRARIES rave::synthetic ${CMAKE_DL_LIBS})
foreach(plugin ransac mlesac gnc none)
  add_dependencies(rejectors_abi_test rave_plugin_${plugin})
endforeach()
