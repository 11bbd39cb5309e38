# The host's side of the plugin ABI: the typed client and the one output check.
rave_add_test(client_test SOURCES client_test.cpp LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(client_test rave_plugin_ransac rave_plugin_ls)
rave_add_test(validate_test SOURCES validate_test.cpp LIBRARIES rave::plugin_client)
