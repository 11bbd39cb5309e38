# The entry point (plugin.cpp) in the module; the estimator (mlesac.cpp) compiled once into
# rave::plugin_mlesac, which the module and the tests in tests/rejectors link.
rave_add_plugin(mlesac SOURCES plugin.cpp LOGIC mlesac.cpp)
