# The installed package works for an outside plugin author: install this build to a temporary
# prefix, build plugins/template out of tree against it with find_package(rave), and run the
# installed rave with the template's plugin (plugins, plugin-check, estimate, eval).
add_test(NAME install.template_plugin
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${CMAKE_COMMAND}" "${PROJECT_SOURCE_DIR}"
          "${PROJECT_BINARY_DIR}")
set_tests_properties(install.template_plugin PROPERTIES LABELS install TIMEOUT 900)
