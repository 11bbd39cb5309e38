# Robust ego-velocity with Ceres Solver (Levenberg-Marquardt or line-search BFGS).
rave_add_plugin(ceres SOURCES ceres_plugin.cpp LIBRARIES Ceres::ceres)
# Ceres brings in glog and gflags, and gflags keeps its flag registry in a heap singleton that it
# never frees: each time the registry's dlclose() unloaded this plugin, gflags went with it and
# those ~7.7 KB leaked (LeakSanitizer reports them in every process that loads the plugins).
# -z nodelete makes dlclose() keep this library, and so glog and gflags, until the process exits.
target_link_options(rave_plugin_ceres PRIVATE -Wl,-z,nodelete)
