# Closed-form (weighted) total least squares: errors in the directions as well as the Doppler.
rave_add_plugin(tls SOURCES tls_plugin.cpp)
