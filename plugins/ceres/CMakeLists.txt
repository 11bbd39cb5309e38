# Robust ego-velocity with Ceres Solver (Levenberg-Marquardt or line-search BFGS).
rave_add_plugin(ceres SOURCES ceres_plugin.cpp LIBRARIES Ceres::ceres)
