# The entry point (plugin.cpp) in the module; the estimator (gnc.cpp) compiled once into
# rave::plugin_gnc, which the module and the tests in tests/rejectors link.
rave_add_plugin(gnc SOURCES plugin.cpp LOGIC gnc.cpp)
