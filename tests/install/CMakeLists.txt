# The installed package works for an outside plugin author: install this build to a temporary
# prefix, build plugins/template out of tree against it with find_package(rave), and run the
# installed rave with the template's plugin (plugins, plugin-check, estimate, eval).
add_test(NAME install.template_plugin
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${CMAKE_COMMAND}" "${PROJECT_SOURCE_DIR}"
          "${PROJECT_BINARY_DIR}")
# The longest test by far (an install, a configure and a build of its own): COST starts it first
# so that the rest of the suite runs beside it instead of after it, and the template's two
# sources build in parallel.
set_tests_properties(install.template_plugin PROPERTIES LABELS install TIMEOUT 900 COST 1000
  ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)
