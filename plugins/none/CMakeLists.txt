# The entry point (plugin.cpp) in the module; the estimator (none.cpp) compiled once into
# rave::plugin_none, which the module and the tests in tests/rejectors link.
rave_add_plugin(none SOURCES plugin.cpp LOGIC none.cpp)
