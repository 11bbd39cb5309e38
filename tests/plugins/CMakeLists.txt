# The host's side of the plugin ABI: the typed client and the one output check.
rave_add_test(client_test SOURCES client_test.cpp LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(client_test rave_plugin_ransac rave_plugin_ls)
rave_add_test(validate_test SOURCES validate_test.cpp LIBRARIES rave::plugin_client)
# ABI 1.1's linear model: the host's rows, the SDK's n-unknown problem, every in-tree plugin.
rave_add_test(linear_model_test SOURCES linear_model_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic)
foreach(plugin ransac mlesac gnc none ls tls bfgs ceres nlopt)
  add_dependencies(linear_model_test rave_plugin_${plugin})
endforeach()
