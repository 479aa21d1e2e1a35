#include "trinocular/common.h"
#include "trn_config.h"

const char *trn_version_string(void)
{
    return TRN_VERSION_STRING;
}

unsigned trn_version_number(void)
{
    return (unsigned)TRN_VERSION_NUMBER;
}

const char *trn_build_features(void)
{
    return "lapacke"
#if TRN_HAVE_CERES
           " ceres"
#endif
#if TRN_HAVE_GLPK
           " glpk"
#endif
#if TRN_HAVE_CHOLMOD
           " cholmod"
#endif
#if TRN_HAVE_SANITIZE
           " sanitize"
#endif
        ;
}
