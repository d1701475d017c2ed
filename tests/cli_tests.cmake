# Command-line tests: they run the real `decm` on small scenes (bad input and exit codes,
# the hard cases of docs/PERFORMANCE.md, LAMMPS side by side (skipped without lmp), exports,
# sweeps on a real single-node Slurm (slurm_cluster.sh starts and stops its daemons),
# resume identity, outputs). Each is a bash script in tests/cli/.
foreach(t accuracy bad_input resume never_lose integrity run_outputs sweep validate faults hard_cases lammps binding export slurm slurm_cluster)
  add_test(NAME cli.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${t}.sh)
  set_tests_properties(cli.${t} PROPERTIES ENVIRONMENT "DECM=$<TARGET_FILE:decm>" TIMEOUT 600)
endforeach()
