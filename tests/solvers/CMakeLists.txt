# Solver plugins, tested through the C ABI: each test dlopens the built modules from
# RAVE_BUILD_PLUGIN_DIR, so it depends on them being built first; and the SDK's losses and the
# BFGS minimizer directly.
rave_add_test(solvers_test
  SOURCES ls_test.cpp tls_test.cpp solver_agreement_test.cpp losses_test.cpp
          solver_options_test.cpp bfgs_minimizer_test.cpp ceres_losses_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic rave::sdk Ceres::ceres)
add_dependencies(solvers_test rave_plugin_ls rave_plugin_tls rave_plugin_bfgs rave_plugin_ceres
  rave_plugin_nlopt)

rave_add_test(robust_loss_test SOURCES robust_loss_test.cpp LIBRARIES rave::plugin_client rave::synthetic
  LABELS accuracy)
add_dependencies(robust_loss_test rave_plugin_bfgs rave_plugin_ls)
