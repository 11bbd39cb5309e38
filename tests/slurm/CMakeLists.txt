# tools/slurm/ (docs/cluster.md), tested with the real rave:
# - slurm.scripts: argument checks and exit statuses of the scripts, run directly (anywhere);
# - slurm.array_merge_resume: on a real single-node Slurm cluster that the test starts and stops
#   (cluster.sh). Needs root and Debian's slurm-wlm and munge; elsewhere it exits 77 and ctest
#   reports it skipped with the reason. CI runs as root, so CI runs it for real.
find_program(RAVE_BASH bash)
if(RAVE_BASH)
  add_test(NAME slurm.scripts
    COMMAND "${RAVE_BASH}" "${CMAKE_CURRENT_SOURCE_DIR}/scripts_test.sh" "${PROJECT_SOURCE_DIR}"
            $<TARGET_FILE:rave>)
  set_tests_properties(slurm.scripts PROPERTIES LABELS slurm TIMEOUT 60)
  add_test(NAME slurm.array_merge_resume
    COMMAND "${RAVE_BASH}" "${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh" "${PROJECT_SOURCE_DIR}"
            $<TARGET_FILE:rave>)
  set_tests_properties(slurm.array_merge_resume PROPERTIES
    LABELS slurm TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
