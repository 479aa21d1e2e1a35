# Install the build tree into a scratch prefix, then build tests/consumer against it
# twice: with find_package(trinocular) and with pkg-config. Run each binary.
cmake_minimum_required(VERSION 3.25)
string(REPLACE ";" " " flags "${TRN_C_FLAGS}")
set(prefix ${TRN_WORK_DIR}/prefix)
file(REMOVE_RECURSE ${TRN_WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install ${TRN_BUILD_DIR} --prefix ${prefix})

# 1. CMake package config
run(${CMAKE_COMMAND} -S ${TRN_SOURCE_DIR} -B ${TRN_WORK_DIR}/cmake -G ${TRN_GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_C_COMPILER=${TRN_C_COMPILER}
    "-DCMAKE_C_FLAGS=${flags}" "-DCMAKE_EXE_LINKER_FLAGS=${flags}")
run(${CMAKE_COMMAND} --build ${TRN_WORK_DIR}/cmake)
run(${TRN_WORK_DIR}/cmake/consumer_shared)
run(${TRN_WORK_DIR}/cmake/consumer_static)

# 2. pkg-config (shared, with an rpath into the prefix)
find_program(PKG_CONFIG pkg-config REQUIRED)
file(GLOB pcdirs ${prefix}/lib*/pkgconfig ${prefix}/lib/*/pkgconfig)
string(REPLACE ";" ":" pcpath "${pcdirs}")
set(ENV{PKG_CONFIG_PATH} ${pcpath})
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs trinocular
  OUTPUT_VARIABLE pc OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config does not find trinocular in ${pcpath}")
endif()
execute_process(COMMAND ${PKG_CONFIG} --variable=libdir trinocular
  OUTPUT_VARIABLE libdir OUTPUT_STRIP_TRAILING_WHITESPACE)
separate_arguments(pc_args UNIX_COMMAND "${pc}")
separate_arguments(flag_args UNIX_COMMAND "${flags}")
run(${TRN_C_COMPILER} ${flag_args} ${TRN_SOURCE_DIR}/main.c ${pc_args} -lm
    -Wl,-rpath,${libdir} -o ${TRN_WORK_DIR}/consumer_pkgconfig)
run(${TRN_WORK_DIR}/consumer_pkgconfig)
message(STATUS "consumer: CMake (shared, static) and pkg-config builds ran")
