add_executable(bench_geometry bench_geometry.c)
target_link_libraries(bench_geometry PRIVATE trinocular_internal)

find_path(TRN_CBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas x86_64-linux-gnu aarch64-linux-gnu)
if(TRN_CBLAS_INCLUDE_DIR)
  add_executable(bench_kernels bench_kernels.c flop_count.c)
  target_link_libraries(bench_kernels PRIVATE trinocular_internal ${LAPACK_LIBRARIES})
  target_include_directories(bench_kernels PRIVATE ${CMAKE_SOURCE_DIR}/kernels ${CMAKE_CURRENT_SOURCE_DIR}
                             ${TRN_CBLAS_INCLUDE_DIR})
  target_compile_definitions(bench_kernels PRIVATE ${TRN_KERNEL_DEFINES})
else()
  message(STATUS "bench_kernels: cblas.h not found, benchmark not built")
endif()

# Peer: the same residuals through Ceres' autodiff, when Ceres was found.
if(TRN_HAVE_CERES)
  enable_language(CXX)
  add_executable(bench_ceres bench_ceres.cc)
  set_target_properties(bench_ceres PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_link_libraries(bench_ceres PRIVATE trinocular_static Ceres::ceres)
endif()
