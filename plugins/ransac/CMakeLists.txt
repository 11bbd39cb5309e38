# The entry point (plugin.cpp) in the module; the estimator (ransac.cpp) compiled once into
# rave::plugin_ransac, which the module and the tests in tests/rejectors link.
rave_add_plugin(ransac SOURCES plugin.cpp LOGIC ransac.cpp)
