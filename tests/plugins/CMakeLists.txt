# The host's side of the plugin ABI: the typed client and the one output check
# (client_test.cpp, validate_test.cpp), and ABI 1.1's linear model: the host's rows, the SDK's
# n-unknown problem, every in-tree plugin (linear_model_test.cpp).
rave_add_test(plugins_test SOURCES client_test.cpp validate_test.cpp linear_model_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic)
foreach(plugin ransac mlesac gnc none ls tls bfgs ceres nlopt)
  add_dependencies(plugins_test rave_plugin_${plugin})
endforeach()
