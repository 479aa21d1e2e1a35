/**
 * @file trinocular/isa.h
 * @brief The instruction set the residual kernels run on: which ones this build has, which
 *        one runs, and how to choose another (trinocular/residual.h, section res_isa).
 *
 * This is the public face of the kernels' dispatch (kernels/dispatch.c), the one floor of
 * the library that knows nothing of the model: it depends on trinocular/common.h only.
 * trinocular/residual.h includes it.
 */
#ifndef TRINOCULAR_ISA_H
#define TRINOCULAR_ISA_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Name of the ISA the kernels run on: "scalar", "sse2", "avx2", "avx512", "neon", or "none". */
TRN_API const char *trn_kernel_isa(void);

/** @brief The ISAs compiled into this build, space-separated. */
TRN_API const char *trn_kernel_isa_list(void);

/** @brief 1 if the named ISA is compiled in and this machine can run it, else 0. */
TRN_API int trn_kernel_isa_available(const char *name);

/** @brief Why TRINOCULAR_ISA was refused ("" when it was not). */
TRN_API const char *trn_kernel_isa_error(void);

/**
 * @brief Run the kernels on the named ISA from now on ("auto": the best available).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_UNSUPPORTED if it is not compiled in
 *         or this machine cannot run it (the choice is then unchanged).
 */
TRN_API trn_status trn_kernel_force_isa(const char *name);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_ISA_H */
