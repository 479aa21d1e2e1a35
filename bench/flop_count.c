/* The kernel body compiled over the counting vocabulary (bench only). */
#include "simd_count.h"
double trn_flop_counter;
#define KSUFFIX count
#include "residual_body.h"
