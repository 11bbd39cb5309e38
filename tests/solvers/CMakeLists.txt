# Solver plugins, tested through the C ABI: each test dlopens the built modules from
# RAVE_BUILD_PLUGIN_DIR, so it depends on them being built first.
set(rave_solver_plugins rave_plugin_ls)

rave_add_test(ls_test SOURCES ls_test.cpp LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(ls_test rave_plugin_ls)

rave_add_test(tls_test SOURCES tls_test.cpp LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(tls_test rave_plugin_tls rave_plugin_ls)

rave_add_test(solver_agreement_test SOURCES solver_agreement_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(solver_agreement_test rave_plugin_bfgs rave_plugin_ceres rave_plugin_nlopt)

rave_add_test(losses_test SOURCES losses_test.cpp LIBRARIES rave::sdk rave::synthetic)

rave_add_test(robust_loss_test SOURCES robust_loss_test.cpp LIBRARIES rave::plugin_client rave::synthetic
  LABELS accuracy)
add_dependencies(robust_loss_test rave_plugin_bfgs rave_plugin_ls)

rave_add_test(solver_options_test SOURCES solver_options_test.cpp
  LIBRARIES rave::plugin_client rave::synthetic)
add_dependencies(solver_options_test rave_plugin_ls rave_plugin_tls rave_plugin_bfgs
  rave_plugin_ceres rave_plugin_nlopt)

rave_add_test(bfgs_minimizer_test SOURCES bfgs_minimizer_test.cpp LIBRARIES Eigen3::Eigen)
rave_add_test(ceres_losses_test SOURCES ceres_losses_test.cpp LIBRARIES rave::sdk Ceres::ceres)
