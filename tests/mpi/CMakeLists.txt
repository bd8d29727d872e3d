# End-to-end tests of `soadyn rollout` on MPI ranks (label mpi, loopback,
# seconds each); included only when SOADYN_MPI is on.
if(SOADYN_PYTHON_EXECUTABLE)
  set(python ${SOADYN_PYTHON_EXECUTABLE})
else()
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  set(python ${Python3_EXECUTABLE})
endif()

foreach(case np2 np3 more_ranks_than_batch chunked_gather killed_rank rank_throws bad_setup)
  add_test(NAME mpi_rollout_${case}
           COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/rollout_mpi_test.py --soadyn $<TARGET_FILE:soadyn>
                   --mpiexec ${MPIEXEC_EXECUTABLE} --models ${PROJECT_SOURCE_DIR}/models ${case})
  set_tests_properties(mpi_rollout_${case} PROPERTIES LABELS mpi TIMEOUT 120)
endforeach()

# examples/mpi_rollout.py in a short form, when the bindings and mpi4py are there.
if(SOADYN_PYTHON_DIR)
  execute_process(COMMAND ${SOADYN_PYTHON_EXECUTABLE} -c "import mpi4py"
                  RESULT_VARIABLE mpi4py_missing OUTPUT_QUIET ERROR_QUIET)
  if(mpi4py_missing)
    message(STATUS "soadyn: mpi4py missing, examples/mpi_rollout.py is not in the suite")
  else()
    add_test(NAME mpi_example_rollout
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 ${SOADYN_PYTHON_EXECUTABLE}
                     ${PROJECT_SOURCE_DIR}/examples/mpi_rollout.py --batch 37 --steps 50 --record-every 10 --check)
    # Open MPI's root and oversubscription permissions (other MPIs ignore them).
    set_tests_properties(mpi_example_rollout PROPERTIES LABELS mpi TIMEOUT 120
      ENVIRONMENT "PYTHONPATH=${SOADYN_PYTHON_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
      PASS_REGULAR_EXPRESSION "ranks=3 .*bitwise equal")
  endif()
endif()
