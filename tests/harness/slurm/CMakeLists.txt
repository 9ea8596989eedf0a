# harness/slurm on a real single-node Slurm (munged, slurmctld and slurmd started and stopped by
# the script): the smoke experiment as a 3-task job array, merged, equals a single-machine run.
# Needs root and the Debian packages slurm-wlm, munge and sqlite3 (scripts/setup.sh); fails,
# never skips, without them. 30-45 s on 2 cores.
add_test(NAME slurm_integration_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_integration_test.sh $<TARGET_FILE:eqbench> ${PROJECT_SOURCE_DIR})
# Below CTest's timeout: the script's own bounds (3 min per submission) end it first, so its
# cleanup stops the daemons.
set_tests_properties(slurm_integration_test PROPERTIES TIMEOUT 600 LABELS "integration;slurm")
