pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)

function(trn_check_suite name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE trinocular_internal PkgConfig::CHECK ${TRN_PRIVATE_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  # Tests that need the real data find it here (data/ by default; see README).
  if(DEFINED ENV{TRINOCULAR_DATA})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "TRINOCULAR_DATA=$ENV{TRINOCULAR_DATA}")
  endif()
endfunction()

trn_check_suite(test_common)
trn_check_suite(test_geometry)
trn_check_suite(test_appendix)
trn_check_suite(test_network)
trn_check_suite(test_model)
trn_check_suite(test_kernels)
trn_check_suite(test_sampson)
trn_check_suite(test_lm)
trn_check_suite(test_estimate)
trn_check_suite(test_robust)
trn_check_suite(test_triangulate)
trn_check_suite(test_ba)
trn_check_suite(test_threads)
target_link_libraries(test_threads PRIVATE Threads::Threads)
# TRINOCULAR_ISA naming an ISA this machine cannot run: every kernel call is refused.
add_test(NAME test_kernels_env_refusal COMMAND test_kernels)
set_tests_properties(test_kernels_env_refusal PROPERTIES
  ENVIRONMENT "TRINOCULAR_ISA=vax;TRN_TEST_EXPECT_ISA_REFUSED=1")

# An external project built against the installed tree, through find_package and pkg-config.
add_test(NAME test_consumer
  COMMAND ${CMAKE_COMMAND}
    -DTRN_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DTRN_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DTRN_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DTRN_C_COMPILER=${CMAKE_C_COMPILER}
    "-DTRN_C_FLAGS=${TRN_SANITIZE_FLAGS}"
    -DTRN_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(test_consumer PROPERTIES TIMEOUT 300)
# The C example (examples/c), built and run the same two ways.
add_test(NAME test_example_c
  COMMAND ${CMAKE_COMMAND}
    -DTRN_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DTRN_SOURCE_DIR=${CMAKE_SOURCE_DIR}/examples/c
    -DTRN_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/example-c-work
    -DTRN_C_COMPILER=${CMAKE_C_COMPILER}
    "-DTRN_C_FLAGS=${TRN_SANITIZE_FLAGS}"
    -DTRN_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(test_example_c PROPERTIES TIMEOUT 300)

if(TRN_BUILD_PYTHON_TESTS)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME test_python
    COMMAND ${Python3_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(test_python PROPERTIES
    ENVIRONMENT "TRINOCULAR_LIB=$<TARGET_FILE:trinocular>;PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
endif()

# The kernel tables of every compiled ISA against the scalar one (also cross-built for
# aarch64 and run under qemu by .ci/run).
if(TRN_KERNEL_ISAS)
  add_executable(test_kernels_isa test_kernels_isa.c)
  target_link_libraries(test_kernels_isa PRIVATE trinocular_internal)
  target_include_directories(test_kernels_isa PRIVATE ${CMAKE_SOURCE_DIR}/kernels)
  target_compile_definitions(test_kernels_isa PRIVATE ${TRN_KERNEL_DEFINES})
  add_test(NAME test_kernels_isa COMMAND test_kernels_isa)
endif()

# The LM driver against Ceres on the MGH problems, when Ceres is found.
if(TRN_HAVE_CERES)
  enable_language(CXX)
  add_executable(test_lm_ceres test_lm_ceres.cc)
  set_target_properties(test_lm_ceres PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(test_lm_ceres PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_lm_ceres PRIVATE trinocular_static Ceres::ceres)
  add_test(NAME test_lm_ceres COMMAND test_lm_ceres)
  # The Ceres backend of the bundle adjustment (libtrinocular_ceres) on the shared libraries.
  add_executable(test_ba_ceres test_ba_ceres.c)
  target_link_libraries(test_ba_ceres PRIVATE trinocular_ceres trinocular PkgConfig::CHECK)
  add_test(NAME test_ba_ceres COMMAND test_ba_ceres)
endif()

# The network benchmark runs and reports every row (speed is read from its JSON, never
# asserted): a status other than 0 fails, except 10 (no GLPK in this build) on lp rows.
if(TRN_BUILD_BENCH)
  add_test(NAME test_bench_smoke COMMAND bench_network --runs 1)
  set_tests_properties(test_bench_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "\"approach\": \"none\", \"status\": 0"
    FAIL_REGULAR_EXPRESSION "\"status\": ([1-9]|1[1-9])[,}]")
endif()
