# Closed-form (weighted) least squares: the fast solver everything else is compared with.
rave_add_plugin(ls SOURCES ls_plugin.cpp)
