# The installed package works for an outside plugin author: install this build to a temporary
# prefix, build plugins/template out of tree against it with find_package(rave), and run the
# installed rave with the template's plugin (plugins, plugin-check, estimate, eval).
add_test(NAME install.template_plugin
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${CMAKE_COMMAND}" "${PROJECT_SOURCE_DIR}"
          "${PROJECT_BINARY_DIR}"
          # The template is built with this tree's compilers and flags: the installed static
          # libraries (conformance, client) are compiled with them, e.g. with the sanitizers of
          # tests/sanitize.sh, and link only into code built the same way.
          "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
          "-DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
          "-DCMAKE_C_FLAGS=${CMAKE_C_FLAGS}" "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
          "-DCMAKE_C_FLAGS_RELWITHDEBINFO=${CMAKE_C_FLAGS_RELWITHDEBINFO}"
          "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=${CMAKE_CXX_FLAGS_RELWITHDEBINFO}"
          "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          "-DCMAKE_MODULE_LINKER_FLAGS=${CMAKE_MODULE_LINKER_FLAGS}"
          "-DCMAKE_SHARED_LINKER_FLAGS=${CMAKE_SHARED_LINKER_FLAGS}")
# The longest test by far (an install, a configure and a build of its own): COST starts it first
# so that the rest of the suite runs beside it instead of after it, and the template's two
# sources build in parallel.
set_tests_properties(install.template_plugin PROPERTIES LABELS install TIMEOUT 900 COST 1000
  ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)
