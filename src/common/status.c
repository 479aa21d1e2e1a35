#include "trinocular/common.h"

static const char *const status_names[TRN_STATUS_COUNT] = {
    "TRN_OK: success",
    "TRN_ERR_NULL_POINTER: a required pointer argument is NULL",
    "TRN_ERR_INVALID_ARGUMENT: an argument is out of its documented range",
    "TRN_ERR_BAD_STRIDE: a stride is smaller than the item it steps over",
    "TRN_ERR_NONFINITE: an input contains NaN or Inf",
    "TRN_ERR_ZERO_VECTOR: a homogeneous input is the zero vector",
    "TRN_ERR_NOT_A_LINE: a 6-vector required to be a line fails the Klein test",
    "TRN_ERR_DEGENERATE: the inputs are degenerate for this call",
    "TRN_ERR_RANGE: a result is not representable as a finite double",
    "TRN_ERR_LAPACK: LAPACK reported a failure",
    "TRN_ERR_UNSUPPORTED: not available in this build or on this machine",
    "TRN_ERR_TOO_FEW_POINTS: fewer data than the method needs",
    "TRN_ERR_NO_MEMORY: an allocation failed",
    "TRN_ERR_NO_CONSENSUS: no model explains a meaningful share of the data",
    "TRN_ERR_DISCONNECTED: the views fall apart; a partial result is written",
};

const char *trn_status_string(int status)
{
    if (status < 0 || status >= TRN_STATUS_COUNT)
        return "unknown";
    return status_names[status];
}
