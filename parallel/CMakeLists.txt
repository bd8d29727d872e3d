# Threading: for_each_block over serial / oneTBB / OpenMP backends, the
# threaded batch kernels and the two-thread CRB inverse dynamics.
find_package(TBB CONFIG)
find_package(OpenMP COMPONENTS CXX)

add_library(soadyn_parallel
  batch_derivatives.cpp
  batch_eval.cpp
  batch_tiles.cpp
  control_law.cpp
  derivative_scratch.cpp
  for_each_block.cpp
  prepared_model.cpp
  reference_dynamics.cpp
  rollout.cpp
  rollout_frames.cpp
  rollout_derivatives.cpp
  simd_dynamics.cpp
  two_thread_crb.cpp)
add_library(soadyn::parallel ALIAS soadyn_parallel)
target_link_libraries(soadyn_parallel PUBLIC soadyn::core PRIVATE soadyn::simd $<BUILD_INTERFACE:soadyn_warnings>)
if(TBB_FOUND)
  target_link_libraries(soadyn_parallel PRIVATE TBB::tbb)
  target_compile_definitions(soadyn_parallel PRIVATE SOADYN_HAVE_TBB=1)
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(soadyn_parallel PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(soadyn_parallel PRIVATE SOADYN_HAVE_OPENMP=1)
endif()
message(STATUS "soadyn threading backends: serial TBB=${TBB_FOUND} OpenMP=${OpenMP_CXX_FOUND}")
