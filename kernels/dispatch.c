/* Choosing the kernel table once (thread-safe) from what the CPU and the OS support,
 * overridable by the environment variable TRINOCULAR_ISA and by trn_kernel_force_isa. */
#define _POSIX_C_SOURCE 200112L
#include "kernel.h"
#include "trinocular/isa.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define TRN_X86 1
#endif
#if defined(__aarch64__) && defined(__linux__)
#include <sys/auxv.h>
#endif

static const trn_kernel_table *const all_tables[] = {
    &trn_kernels_scalar,
#if defined(TRN_KERNEL_SSE2)
    &trn_kernels_sse2,
#endif
#if defined(TRN_KERNEL_AVX2)
    &trn_kernels_avx2,
#endif
#if defined(TRN_KERNEL_AVX512)
    &trn_kernels_avx512,
#endif
#if defined(TRN_KERNEL_NEON)
    &trn_kernels_neon,
#endif
};
#define NTABLES (sizeof all_tables / sizeof all_tables[0])

#if defined(TRN_X86)
static unsigned long long xgetbv0(void)
{
    unsigned int lo, hi;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return ((unsigned long long)hi << 32) | lo;
}
#endif

const trn_kernel_table *const *trn_kernel_tables(size_t *count)
{
    *count = NTABLES;
    return all_tables;
}

/* Can this machine run the table named `name` (CPU feature and OS register state)? */
int trn_kernel_cpu_supports(const char *name)
{
    if (strcmp(name, "scalar") == 0)
        return 1;
#if defined(TRN_X86)
    unsigned int a, b, c, d;
    if (!__get_cpuid(1, &a, &b, &c, &d))
        return 0;
    if (strcmp(name, "sse2") == 0)
        return (d & bit_SSE2) != 0;
    const int osxsave = (c & bit_OSXSAVE) != 0, fma = (c & bit_FMA) != 0;
    if (!osxsave)
        return 0;
    const unsigned long long xcr0 = xgetbv0();
    const int ymm = (xcr0 & 0x6) == 0x6, zmm = (xcr0 & 0xe6) == 0xe6;
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d))
        return 0;
    if (strcmp(name, "avx2") == 0)
        return ymm && fma && (b & bit_AVX2) != 0;
    if (strcmp(name, "avx512") == 0)
        return zmm && (b & bit_AVX512F) != 0;
    return 0;
#elif defined(__aarch64__)
    /* Advanced SIMD is mandatory on aarch64; ask the kernel anyway where it can say. */
    if (strcmp(name, "neon") == 0) {
#if defined(__linux__) && defined(HWCAP_ASIMD)
        return (getauxval(AT_HWCAP) & HWCAP_ASIMD) != 0;
#else
        return 1;
#endif
    }
    return 0;
#else
    return 0;
#endif
}

static const trn_kernel_table *find_table(const char *name)
{
    for (size_t i = 0; i < NTABLES; ++i)
        if (strcmp(all_tables[i]->name, name) == 0)
            return all_tables[i];
    return NULL;
}

static const trn_kernel_table *best_table(void)
{
    const trn_kernel_table *best = &trn_kernels_scalar;
    for (size_t i = 0; i < NTABLES; ++i) /* tables are listed from the slowest to the fastest */
        if (trn_kernel_cpu_supports(all_tables[i]->name))
            best = all_tables[i];
    return best;
}

static pthread_once_t once = PTHREAD_ONCE_INIT;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static const trn_kernel_table *active;  /* guarded by lock after init */
static char env_error[160];

static void init(void)
{
    const char *env = getenv("TRINOCULAR_ISA");
    if (env && *env) {
        const trn_kernel_table *t = find_table(env);
        if (t && trn_kernel_cpu_supports(env)) {
            active = t;
            return;
        }
        snprintf(env_error, sizeof env_error, "TRINOCULAR_ISA=%.40s: %s", env,
                 t ? "this machine cannot run it" : "not an ISA of this build");
        /* The one message the library prints: an environment override cannot return a status. */
        fprintf(stderr, "trinocular: %s; the kernels refuse to run until an ISA is forced\n", env_error);
        active = NULL;
        return;
    }
    active = best_table();
}

const trn_kernel_table *trn_kernel_active(void)
{
    pthread_once(&once, init);
    pthread_mutex_lock(&lock);
    const trn_kernel_table *t = active;
    pthread_mutex_unlock(&lock);
    return t;
}

const char *trn_kernel_isa(void)
{
    const trn_kernel_table *t = trn_kernel_active();
    return t ? t->name : "none";
}

const char *trn_kernel_isa_error(void)
{
    pthread_once(&once, init);
    return env_error;
}

int trn_kernel_isa_available(const char *name)
{
    return name && find_table(name) && trn_kernel_cpu_supports(name);
}

const char *trn_kernel_isa_list(void)
{
    static const char list[] = "scalar"
#if defined(TRN_KERNEL_SSE2)
                               " sse2"
#endif
#if defined(TRN_KERNEL_AVX2)
                               " avx2"
#endif
#if defined(TRN_KERNEL_AVX512)
                               " avx512"
#endif
#if defined(TRN_KERNEL_NEON)
                               " neon"
#endif
        ;
    return list;
}

trn_status trn_kernel_force_isa(const char *name)
{
    if (!name)
        return TRN_ERR_NULL_POINTER;
    pthread_once(&once, init);
    const trn_kernel_table *t = strcmp(name, "auto") == 0 ? best_table() : find_table(name);
    if (!t || !trn_kernel_cpu_supports(t->name))
        return TRN_ERR_UNSUPPORTED;
    pthread_mutex_lock(&lock);
    active = t;
    pthread_mutex_unlock(&lock);
    return TRN_OK;
}
