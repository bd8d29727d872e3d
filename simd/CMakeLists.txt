# soadyn_simd: batched SoA kernels (depends on soadyn::core only).
#
# Each kernel family (simd/kernel_families.hpp) is compiled once per ISA, each
# in its own translation unit generated from kernel_unit.cpp.in and built with
# that ISA's flags (never -march=native); everything else uses the baseline
# flags.
find_package(xsimd 8 REQUIRED)

add_library(soadyn_simd
  batch_derivatives.cpp
  batch_dynamics.cpp
  batch_frames.cpp
  batch_model.cpp
  isa.cpp
  layout.cpp)
add_library(soadyn::simd ALIAS soadyn_simd)
# xsimd is header-only; take its include directory rather than the imported
# target, whose interface names an xtl library this build does not use.
get_target_property(SOADYN_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(soadyn_simd SYSTEM PRIVATE ${SOADYN_XSIMD_INCLUDE})
target_link_libraries(soadyn_simd PUBLIC soadyn::core PRIVATE $<BUILD_INTERFACE:soadyn_warnings>)

# The kernels are written as a·b + c; let g++ fuse them where the ISA has FMA
# (the reference core/ is built without it, so the two differ in the last bits).
set(SOADYN_SIMD_FLAGS_scalar -ffp-contract=fast)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(SOADYN_SIMD_ALL_ISAS scalar sse2 avx2 avx512)
  set(SOADYN_SIMD_FLAGS_sse2 -ffp-contract=fast)
  set(SOADYN_SIMD_FLAGS_avx2 -mavx2 -mfma -ffp-contract=fast)
  set(SOADYN_SIMD_FLAGS_avx512 -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl -mfma -ffp-contract=fast)
  target_compile_definitions(soadyn_simd PRIVATE SOADYN_SIMD_X86=1)
else()
  set(SOADYN_SIMD_ALL_ISAS scalar)
  target_compile_definitions(soadyn_simd PRIVATE SOADYN_SIMD_X86=0)
endif()
# SOADYN_SIMD_ISAS narrows the list: empty (the default) builds every ISA of
# the architecture; "host" only those this machine runs (read from
# /proc/cpuinfo: the sanitizer builds, which run only what the CPU runs);
# a list such as "scalar;avx2" exactly those (scalar is always built). The
# dispatcher reports an ISA left out as not supported by this build.
set(SOADYN_SIMD_ISAS "" CACHE STRING "ISAs to build the SIMD kernels for: empty (all), host, or a list")
set(SOADYN_SIMD_ISA_CPU_FLAGS_sse2 sse2)
set(SOADYN_SIMD_ISA_CPU_FLAGS_avx2 avx2 fma)
set(SOADYN_SIMD_ISA_CPU_FLAGS_avx512 avx512f avx512cd avx512dq avx512bw avx512vl fma)
if(SOADYN_SIMD_ISAS STREQUAL "host" AND EXISTS /proc/cpuinfo)
  file(STRINGS /proc/cpuinfo SOADYN_CPU_FLAGS REGEX "^flags" LIMIT_COUNT 1)
  set(host_isas scalar)
  foreach(ISA ${SOADYN_SIMD_ALL_ISAS})
    set(runs TRUE)
    foreach(flag ${SOADYN_SIMD_ISA_CPU_FLAGS_${ISA}})
      if(NOT SOADYN_CPU_FLAGS MATCHES " ${flag}( |$)")
        set(runs FALSE)
      endif()
    endforeach()
    if(runs AND NOT ISA STREQUAL "scalar")
      list(APPEND host_isas ${ISA})
    endif()
  endforeach()
  set(SOADYN_SIMD_BUILT_ISAS ${host_isas})
elseif(SOADYN_SIMD_ISAS STREQUAL "" OR SOADYN_SIMD_ISAS STREQUAL "host")
  set(SOADYN_SIMD_BUILT_ISAS ${SOADYN_SIMD_ALL_ISAS})
else()
  set(SOADYN_SIMD_BUILT_ISAS scalar)
  foreach(ISA ${SOADYN_SIMD_ISAS})
    if(NOT ISA IN_LIST SOADYN_SIMD_ALL_ISAS)
      message(FATAL_ERROR "SOADYN_SIMD_ISAS: '${ISA}' is not one of ${SOADYN_SIMD_ALL_ISAS}")
    endif()
    list(APPEND SOADYN_SIMD_BUILT_ISAS ${ISA})
  endforeach()
  list(REMOVE_DUPLICATES SOADYN_SIMD_BUILT_ISAS)
endif()
message(STATUS "soadyn SIMD kernels for: ${SOADYN_SIMD_BUILT_ISAS}")
foreach(ISA ${SOADYN_SIMD_BUILT_ISAS})
  string(TOUPPER ${ISA} ISA_UPPER)
  target_compile_definitions(soadyn_simd PRIVATE SOADYN_SIMD_BUILT_${ISA_UPPER}=1)
endforeach()
set(SOADYN_SIMD_ISA_ENUM_scalar kScalar)
set(SOADYN_SIMD_ISA_ENUM_sse2 kSse2)
set(SOADYN_SIMD_ISA_ENUM_avx2 kAvx2)
set(SOADYN_SIMD_ISA_ENUM_avx512 kAvx512)

# One unit <family>_<isa>.cpp per kernel family and ISA.
file(STRINGS kernel_families.hpp SOADYN_SIMD_FAMILY_LINES REGEX "^ *k[A-Za-z0-9]+, *// kernel ")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS kernel_families.hpp kernel_unit.cpp.in)
foreach(line ${SOADYN_SIMD_FAMILY_LINES})
  string(REGEX REPLACE "^ *(k[A-Za-z0-9]+), *// kernel ([a-z0-9_]+).*$" "\\1;\\2" parsed "${line}")
  list(GET parsed 0 FAMILY_ENUM)
  list(GET parsed 1 FAMILY)
  foreach(ISA ${SOADYN_SIMD_BUILT_ISAS})
    set(ISA_ENUM ${SOADYN_SIMD_ISA_ENUM_${ISA}})
    set(unit ${CMAKE_CURRENT_BINARY_DIR}/units/${FAMILY}_${ISA}.cpp)
    configure_file(kernel_unit.cpp.in ${unit} @ONLY)
    target_sources(soadyn_simd PRIVATE ${unit})
    set_source_files_properties(${unit} PROPERTIES COMPILE_OPTIONS "${SOADYN_SIMD_FLAGS_${ISA}}")
  endforeach()
endforeach()
