/* External consumer: three rays through one point must converge (PHT Prop. 2). */
#include <trinocular.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

int main(void)
{
    if (strcmp(trn_version_string(), TRN_VERSION_STRING) != 0) {
        fprintf(stderr, "header %s, library %s\n", TRN_VERSION_STRING, trn_version_string());
        return 1;
    }
    const double P[4] = {1, 2, 3, 1}, A[4] = {0, 1, 0, 1}, B[4] = {2, 0, 1, 1}, C[4] = {1, 1, 5, 2};
    double l1[6], l2[6], l3[6], point[4];
    int conv = 0;
    if (trn_plucker(P, A, l1) || trn_plucker(P, B, l2) || trn_plucker(P, C, l3) ||
        trn_lines_converge(l1, l2, l3, trn_default_tolerance(), &conv, point) || !conv)
        return 1;
    const double s = point[3] / P[3];
    for (int i = 0; i < 4; ++i)
        if (fabs(point[i] - s * P[i]) > 1e-12)
            return 1;
    printf("consumer: trinocular %s, the rays meet at (%.3f, %.3f, %.3f, %.3f)\n", trn_version_string(),
           point[0] / point[3], point[1] / point[3], point[2] / point[3], 1.0);
    return 0;
}
