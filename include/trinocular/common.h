/**
 * @file trinocular/common.h
 * @brief Export macro, status codes, version and shared constants of trinocular.
 *
 * Conventions that hold for the whole API (README.md, "API conventions"):
 * - Every fallible function returns a ::trn_status; ::TRN_OK is 0. Outputs go
 *   through pointers owned by the caller. On any status other than ::TRN_OK the
 *   outputs are left untouched unless the function says otherwise.
 * - Points and planes of P^3 are double[4], lines (Plücker vectors) double[6],
 *   image points double[3] (homogeneous), matrices row-major (a 4x3 matrix is a
 *   double[12], a 4x4 a double[16]).
 * - Batched functions take a count n and, per array, a stride in doubles between
 *   consecutive items.
 * - Every function is thread-safe on distinct outputs; the library has no mutable
 *   global state.
 */
#ifndef TRINOCULAR_COMMON_H
#define TRINOCULAR_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "trinocular/version.h"

#if defined(_WIN32) && !defined(TRN_STATIC)
#  if defined(TRN_BUILDING_LIBRARY)
#    define TRN_API __declspec(dllexport)
#  else
#    define TRN_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__) || defined(__clang__)
#  define TRN_API __attribute__((visibility("default")))
#else
#  define TRN_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Status of a call. The numeric values are part of the ABI and never change.
 */
typedef enum trn_status {
    TRN_OK = 0,                   /**< success */
    TRN_ERR_NULL_POINTER = 1,     /**< a required pointer argument is NULL */
    TRN_ERR_INVALID_ARGUMENT = 2, /**< an argument is out of its documented range (e.g. a negative tolerance) */
    TRN_ERR_BAD_STRIDE = 3,       /**< a stride is smaller than the item it steps over */
    TRN_ERR_NONFINITE = 4,        /**< an input contains NaN or Inf */
    TRN_ERR_ZERO_VECTOR = 5,      /**< a homogeneous input (point, plane, line) is the zero vector */
    TRN_ERR_NOT_A_LINE = 6,       /**< a 6-vector required to be a line fails the Klein test */
    TRN_ERR_DEGENERATE = 7,       /**< the inputs are degenerate for this call (coincident points, lines not distinct, ...) */
    TRN_ERR_RANGE = 8,            /**< a result is outside the range of double (overflow, or underflow to zero) */
    TRN_ERR_LAPACK = 9,           /**< LAPACK reported a failure */
    TRN_ERR_UNSUPPORTED = 10,     /**< not available in this build or on this machine (an ISA, a backend) */
    TRN_ERR_TOO_FEW_POINTS = 11,  /**< fewer data than the method needs */
    TRN_ERR_NO_MEMORY = 12        /**< an allocation failed */
} trn_status;

/** Number of status codes: valid codes are 0 .. TRN_STATUS_COUNT - 1. */
#define TRN_STATUS_COUNT 13

/**
 * @brief Name and one-line meaning of a status code.
 * @param status any integer; values outside the enum give "unknown status".
 * @return a static NUL-terminated string, never NULL.
 */
TRN_API const char *trn_status_string(int status);

/**
 * @brief Version of the library at run time, "MAJOR.MINOR.PATCH".
 *
 * Compare with ::TRN_VERSION_STRING to detect a header/library mismatch.
 * @return a static string, never NULL.
 */
TRN_API const char *trn_version_string(void);

/** @brief Run-time version number, TRN_VERSION_NUMBER of the built library. */
TRN_API unsigned trn_version_number(void);

/**
 * @brief Build features as a static string of space-separated words, e.g.
 * "lapacke ceres glpk" (optional backends appear only when compiled in).
 */
TRN_API const char *trn_build_features(void);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_COMMON_H */
