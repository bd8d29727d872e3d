# ctest install_consumer (cmake -P): installs the build tree BUILD_DIR into a
# fresh prefix under WORK_DIR, builds this folder's project against it with
# the same generator, compiler and flags, and runs it on the installed Panda;
# then checks the installed command line and, if PYTHON is set, imports the
# installed Python package (PYTHON_DIR, relative to the prefix).
set(prefix ${WORK_DIR}/prefix)
set(consumer ${WORK_DIR}/consumer)
file(REMOVE_RECURSE ${WORK_DIR})

# Runs the command, failing the test if it fails.
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()

step(${CMAKE_COMMAND} --install ${BUILD_DIR} --config ${CONFIG} --prefix ${prefix})
step(${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR} -B ${consumer} -G ${GENERATOR}
     -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
     -DCMAKE_CXX_FLAGS=${CXX_FLAGS} -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_PREFIX_PATH=${prefix})
step(${CMAKE_COMMAND} --build ${consumer} --config ${CONFIG})

# The package must have come from the prefix, not from anywhere else.
file(STRINGS ${consumer}/CMakeCache.txt soadyn_dir REGEX "^soadyn_DIR:")
string(FIND "${soadyn_dir}" "=${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "find_package(soadyn) did not use ${prefix}: ${soadyn_dir}")
endif()

set(panda ${prefix}/share/soadyn/models/panda.urdf)
# Where a single- or a multi-config generator puts it.
file(GLOB app ${consumer}/consumer ${consumer}/${CONFIG}/consumer)
step(${app} ${panda})
step(${prefix}/bin/soadyn info --model ${panda})
if(PYTHON)
  # No semicolons: step() would split the program at them.
  set(program "import numpy, soadyn
assert soadyn.__file__.startswith('${prefix}/'), soadyn.__file__
zero = numpy.zeros(7)
print(soadyn.__file__, soadyn.Model.from_urdf('${panda}').fd(zero, zero, zero))")
  step(${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR} ${PYTHON} -c ${program})
endif()
