cmake_minimum_required(VERSION 3.25)
project(trinocular
  VERSION 0.2.0
  DESCRIPTION "Three-view geometry after Ponce, Hebert and Trager; network calibration after Courchay et al."
  LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------- options
set(TRN_WITH_CERES AUTO CACHE STRING "Ceres backend and benchmark peer: AUTO (on when found), ON, OFF")
set(TRN_WITH_GLPK AUTO CACHE STRING "GLPK linear-programming backend: AUTO (on when found), ON, OFF")
set_property(CACHE TRN_WITH_CERES PROPERTY STRINGS AUTO ON OFF)
set_property(CACHE TRN_WITH_GLPK PROPERTY STRINGS AUTO ON OFF)
set(TRN_WITH_CHOLMOD AUTO CACHE STRING "CHOLMOD (SuiteSparse) sparse Cholesky of the network BA's reduced camera system: AUTO, ON, OFF")
set_property(CACHE TRN_WITH_CHOLMOD PROPERTY STRINGS AUTO ON OFF)
option(TRN_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRN_BUILD_TESTS "Build the Check test suites and register them with CTest" ON)
option(TRN_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(TRN_BUILD_PYTHON_TESTS "Also register the pytest suite with CTest" OFF)
option(TRN_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; configure with -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link,address,undefined)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wpedantic -Werror)
endif()

set(TRN_SANITIZE_FLAGS "")
if(TRN_SANITIZE)
  set(TRN_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${TRN_SANITIZE_FLAGS})
  add_link_options(${TRN_SANITIZE_FLAGS})
endif()

# ---------------------------------------------------------------- dependencies
find_package(PkgConfig REQUIRED)

# LAPACKE + a BLAS/LAPACK (OpenBLAS on Debian provides both).
find_path(TRN_LAPACKE_INCLUDE_DIR lapacke.h PATH_SUFFIXES openblas lapacke)
find_library(TRN_LAPACKE_LIBRARY NAMES lapacke)
find_package(LAPACK REQUIRED)
if(NOT TRN_LAPACKE_INCLUDE_DIR OR NOT TRN_LAPACKE_LIBRARY)
  message(FATAL_ERROR "LAPACKE not found: install liblapacke-dev (and libopenblas-dev)")
endif()
find_library(TRN_MATH_LIBRARY m)

function(trn_optional_dependency option found_var name)
  if(${option} STREQUAL "ON" AND NOT ${found_var})
    message(FATAL_ERROR "${option}=ON but ${name} was not found")
  endif()
  if(${option} STREQUAL "OFF" OR NOT ${found_var})
    set(${found_var} FALSE PARENT_SCOPE)
  endif()
endfunction()

set(TRN_HAVE_CERES FALSE)
if(NOT TRN_WITH_CERES STREQUAL "OFF")
  find_package(Ceres QUIET)
  set(TRN_HAVE_CERES ${Ceres_FOUND})
endif()
trn_optional_dependency(TRN_WITH_CERES TRN_HAVE_CERES "Ceres (libceres-dev)")

set(TRN_HAVE_GLPK FALSE)
if(NOT TRN_WITH_GLPK STREQUAL "OFF")
  find_path(TRN_GLPK_INCLUDE_DIR glpk.h)
  find_library(TRN_GLPK_LIBRARY glpk)
  if(TRN_GLPK_INCLUDE_DIR AND TRN_GLPK_LIBRARY)
    set(TRN_HAVE_GLPK TRUE)
  endif()
endif()
trn_optional_dependency(TRN_WITH_GLPK TRN_HAVE_GLPK "GLPK (libglpk-dev)")

set(TRN_HAVE_CHOLMOD FALSE)
if(NOT TRN_WITH_CHOLMOD STREQUAL "OFF")
  find_path(TRN_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(TRN_CHOLMOD_LIBRARY cholmod)
  if(TRN_CHOLMOD_INCLUDE_DIR AND TRN_CHOLMOD_LIBRARY)
    set(TRN_HAVE_CHOLMOD TRUE)
  endif()
endif()
trn_optional_dependency(TRN_WITH_CHOLMOD TRN_HAVE_CHOLMOD "CHOLMOD (libsuitesparse-dev)")

message(STATUS "trinocular ${PROJECT_VERSION}: Ceres=${TRN_HAVE_CERES} GLPK=${TRN_HAVE_GLPK} CHOLMOD=${TRN_HAVE_CHOLMOD} sanitize=${TRN_SANITIZE}")

# ---------------------------------------------------------------- library
foreach(v TRN_HAVE_CERES TRN_HAVE_GLPK TRN_HAVE_CHOLMOD TRN_SANITIZE)
  if(${v})
    set(${v}_01 1)
  else()
    set(${v}_01 0)
  endif()
endforeach()
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/include/trinocular/version.h @ONLY)
configure_file(cmake/config.h.in ${CMAKE_BINARY_DIR}/src/trn_config.h @ONLY)

set(TRN_SOURCES
  src/common/status.c
  src/common/version.c
  src/common/rng.c
  src/common/linalg.c
  src/common/blas_threads.c
  src/common/parallel.c
  src/geometry/lines.c
  src/geometry/minors.c
  src/geometry/configuration.c
  src/geometry/join_system.c
  src/geometry/ambiguity.c
  src/two_view/two_view.c
  src/two_view/fundamental.c
  src/network/triplet.c
  src/network/loop.c
  src/network/alternating.c
  src/network/register.c
  src/network/lp_glpk.c
  src/network/calibrate.c
  src/network/sequence.c
  src/network/segments.c
  src/network/order.c
  src/network/dproj.c
  src/network/scene.c
  src/network/views.c
  src/network/frames.c
  src/network/triplet_fit.c
  src/network/finish.c
  src/network/bundle.c
  src/network/graph.c
  src/network/calibrate_graph.c
  src/model/model.c
  src/model/lines.c
  src/model/params.c
  src/model/scene.c
  src/lm/lm.c
  src/estimate/linear.c
  src/estimate/six_point.c
  src/estimate/ransac.c
  src/estimate/robust.c
  src/estimate/robust_score.c
  src/estimate/robust_sample.c
  src/estimate/robust_plane.c
  src/estimate/normalise.c
  src/estimate/estimate.c
  src/estimate/atlas.c
  src/estimate/triangulate.c
  src/estimate/ba.c
  src/estimate/many.c
  src/residual/api.c
  src/abi/abi.c
  kernels/dispatch.c
  kernels/residual_scalar.c)

# Kernels per ISA: one body (kernels/residual_body.h), one file per ISA compiled with its
# own flags; dispatch.c learns which exist through TRN_KERNEL_<ISA>.
include(CheckCCompilerFlag)
set(TRN_KERNEL_ISAS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  check_c_compiler_flag("-msse2" TRN_CC_SSE2)
  check_c_compiler_flag("-mavx2 -mfma" TRN_CC_AVX2)
  check_c_compiler_flag("-mavx512f" TRN_CC_AVX512)
  # TRN_KERNEL_FLAGS_<isa>: the flags of every file written in that ISA's vocabulary
  # (kernels/simd_<isa>.h), the kernels here and bench/'s probes
  set(TRN_KERNEL_FLAGS_sse2 "-msse2")
  set(TRN_KERNEL_FLAGS_avx2 "-mavx2;-mfma")
  set(TRN_KERNEL_FLAGS_avx512 "-mavx512f")
  if(TRN_CC_SSE2)
    list(APPEND TRN_KERNEL_ISAS sse2)
  endif()
  if(TRN_CC_AVX2)
    list(APPEND TRN_KERNEL_ISAS avx2)
  endif()
  if(TRN_CC_AVX512)
    list(APPEND TRN_KERNEL_ISAS avx512)
  endif()
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  list(APPEND TRN_KERNEL_ISAS neon)
endif()
foreach(isa ${TRN_KERNEL_ISAS})
  list(APPEND TRN_SOURCES kernels/residual_${isa}.c)
  if(TRN_KERNEL_FLAGS_${isa})
    set_source_files_properties(kernels/residual_${isa}.c PROPERTIES COMPILE_OPTIONS "${TRN_KERNEL_FLAGS_${isa}}")
  endif()
  string(TOUPPER ${isa} ISA)
  list(APPEND TRN_KERNEL_DEFINES TRN_KERNEL_${ISA})
endforeach()
message(STATUS "trinocular kernels: scalar ${TRN_KERNEL_ISAS}")
find_package(Threads REQUIRED)

add_library(trinocular_objects OBJECT ${TRN_SOURCES})
target_include_directories(trinocular_objects
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
  PRIVATE
    ${CMAKE_SOURCE_DIR}/src
    ${CMAKE_BINARY_DIR}/src
    ${TRN_LAPACKE_INCLUDE_DIR})
target_compile_definitions(trinocular_objects PRIVATE TRN_BUILDING_LIBRARY ${TRN_KERNEL_DEFINES})

set(TRN_PRIVATE_LIBS ${TRN_LAPACKE_LIBRARY} ${LAPACK_LIBRARIES} Threads::Threads)
set(TRN_PC_GLPK "")
if(TRN_HAVE_GLPK)
  list(APPEND TRN_PRIVATE_LIBS ${TRN_GLPK_LIBRARY})
  target_include_directories(trinocular_objects PRIVATE ${TRN_GLPK_INCLUDE_DIR})
  set(TRN_PC_GLPK " -lglpk")
endif()
if(TRN_HAVE_CHOLMOD)
  list(APPEND TRN_PRIVATE_LIBS ${TRN_CHOLMOD_LIBRARY})
  target_include_directories(trinocular_objects PRIVATE ${TRN_CHOLMOD_INCLUDE_DIR})
  string(APPEND TRN_PC_GLPK " -lcholmod")
endif()
if(TRN_MATH_LIBRARY)
  list(APPEND TRN_PRIVATE_LIBS ${TRN_MATH_LIBRARY})
endif()

add_library(trinocular SHARED $<TARGET_OBJECTS:trinocular_objects>)
add_library(trinocular_static STATIC $<TARGET_OBJECTS:trinocular_objects>)
foreach(t trinocular trinocular_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PRIVATE ${TRN_PRIVATE_LIBS})
endforeach()
set_target_properties(trinocular PROPERTIES EXPORT_NAME trinocular)
if(NOT SKBUILD) # a wheel carries one file per library (a zip has no symlinks)
  set_target_properties(trinocular PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
endif()
set_target_properties(trinocular_static PROPERTIES
  OUTPUT_NAME trinocular
  EXPORT_NAME trinocular_static)
add_library(trinocular::trinocular ALIAS trinocular)
add_library(trinocular::trinocular_static ALIAS trinocular_static)

# The Ceres backend of the bundle adjustment (trinocular/ba.h, trn_bundle_adjust_ceres): a
# separate shared library on libtrinocular's public API, so that libtrinocular itself keeps
# no C++ or Ceres dependency (its static and pkg-config consumers stay C-only).
if(TRN_HAVE_CERES)
  enable_language(CXX)
  add_library(trinocular_ceres SHARED src/ceres/ba_ceres.cc)
  set_target_properties(trinocular_ceres PROPERTIES
    CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_VISIBILITY_PRESET hidden
    BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
  if(NOT SKBUILD)
    set_target_properties(trinocular_ceres PROPERTIES
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  endif()
  target_compile_definitions(trinocular_ceres PRIVATE TRN_BUILDING_LIBRARY)
  target_link_libraries(trinocular_ceres PUBLIC trinocular PRIVATE Ceres::ceres)
  install(TARGETS trinocular_ceres LIBRARY DESTINATION $<IF:$<BOOL:${SKBUILD}>,trinocular,${CMAKE_INSTALL_LIBDIR}>)
endif()

# Internal code (CLI, tests, bench) links the static library and may use src/ headers.
add_library(trinocular_internal INTERFACE)
target_link_libraries(trinocular_internal INTERFACE trinocular_static)
target_include_directories(trinocular_internal INTERFACE
  ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/src ${TRN_LAPACKE_INCLUDE_DIR})

# ---------------------------------------------------------------- command-line tool
add_executable(trinocular_cli src/cli/main.c src/cli/progress.c src/cli/demo.c src/cli/estimate.c src/cli/experiment.c src/cli/triplets.c src/cli/calibrate.c)
set_target_properties(trinocular_cli PROPERTIES OUTPUT_NAME trinocular)
target_link_libraries(trinocular_cli PRIVATE trinocular_internal)

if(TRN_BUILD_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRN_BUILD_FUZZ needs clang (libFuzzer)")
  endif()
  add_executable(fuzz_triplets tests/fuzz/fuzz_triplets.c src/cli/triplets.c)
  target_link_libraries(fuzz_triplets PRIVATE trinocular_internal)
  target_compile_options(fuzz_triplets PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_triplets PRIVATE -fsanitize=fuzzer,address,undefined)
  add_executable(fuzz_tracks tests/fuzz/fuzz_tracks.c src/cli/triplets.c)
  target_link_libraries(fuzz_tracks PRIVATE trinocular_internal)
  target_compile_options(fuzz_tracks PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_tracks PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# ---------------------------------------------------------------- install
if(SKBUILD)
  # a Python wheel (python/pyproject.toml, scikit-build-core): the library and the command
  # inside the package, where trinocular/_lib.py and trinocular.experiments.command() look
  install(TARGETS trinocular LIBRARY DESTINATION trinocular)
  set_target_properties(trinocular_cli PROPERTIES INSTALL_RPATH "$ORIGIN/..")
  install(TARGETS trinocular_cli RUNTIME DESTINATION trinocular/_bin)
  return()
endif()
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/include/trinocular/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/trinocular)
install(TARGETS trinocular trinocular_static EXPORT trinocularTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS trinocular_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT trinocularTargets NAMESPACE trinocular::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trinocular)
configure_package_config_file(cmake/trinocularConfig.cmake.in
  ${CMAKE_BINARY_DIR}/trinocularConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trinocular)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/trinocularConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/trinocularConfig.cmake ${CMAKE_BINARY_DIR}/trinocularConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trinocular)
# Relocatable: the prefix is found from where the .pc file sits, so that
# `cmake --install --prefix DIR` works for any DIR.
file(RELATIVE_PATH TRN_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(cmake/trinocular.pc.in ${CMAKE_BINARY_DIR}/trinocular.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/trinocular.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---------------------------------------------------------------- tests and bench
if(TRN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
