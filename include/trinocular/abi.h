/**
 * @file trinocular/abi.h
 * @brief The public ABI as data: the value of every public enum constant and the layout
 *        (size, fields, offsets) of every public struct, queryable at run time.
 *
 * For bindings that mirror the C types (the Python package builds its enums from
 * ::trn_abi_enum and checks each ctypes mirror against ::trn_abi_field when it loads the
 * library, so that a stale or mismatched library is refused with a message instead of
 * read wrongly). The tables are made by the compiler (offsetof, sizeof) from the headers
 * of the build.
 */
#ifndef TRINOCULAR_ABI_H
#define TRINOCULAR_ABI_H

#include "trinocular/common.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief The value of the public enum constant `name` (e.g. "TRN_ERROR_SAMPSON").
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for a name that is
 *         not a public enum constant.
 */
TRN_API trn_status trn_abi_enum(const char *name, int *value);

/**
 * @brief The size in bytes of the public struct `name` (e.g. "trn_estimate_options") and
 *        its number of fields (fields may be NULL).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for an unknown name.
 */
TRN_API trn_status trn_abi_struct(const char *name, size_t *size, size_t *fields);

/**
 * @brief Field k (in declaration order) of the public struct `name`: its name (a static
 *        string), offset and size in bytes.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for an unknown
 *         struct or k out of range.
 */
TRN_API trn_status trn_abi_field(const char *name, size_t k, const char **field, size_t *offset, size_t *size);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_ABI_H */
