# Outlier rejectors: the generic sampling loop, each rejector's logic compiled in directly, and
# the built plugin modules through the C ABI (dlopen from RAVE_BUILD_PLUGIN_DIR).
rave_add_test(sampling_test SOURCES sampling_test.cpp LIBRARIES rave::sdk)
