/* This machine's floating-point limits, for docs/performance.md: the core's
 * clock from a chain of dependent double additions (Zen 3: 3 cycles each),
 * and the sustained rate of independent 4-wide (AVX2) multiplications and
 * additions, in double-precision operations per second per thread.
 * Both loops are timed the same way, so on a shared machine (where both
 * are stretched alike when the core is shared) the operations per cycle
 * stay right while the rates are lower bounds; the best of 10 runs each.
 *   gcc -O2 -mavx2 scripts/fp_peak.c -o fp_peak && ./fp_peak
 */
#include <immintrin.h>
#include <stdio.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(void) {
    const long n = 200000000;
    double best_chain = 1e9, best_peak = 1e9;
    for (int rep = 0; rep < 10; rep++) {
        /* A chain: each addition waits for the one before (ten a turn). */
        volatile double seed = 1e-300;
        double x = 0.0, d = seed;
        long turns = n / 10;
        double t0 = now();
        __asm__ volatile(
            "1:\n\t"
            "vaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\t"
            "vaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\t"
            "vaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\tvaddsd %2, %0, %0\n\t"
            "vaddsd %2, %0, %0\n\t"
            "dec %1\n\tjnz 1b"
            : "+x"(x), "+r"(turns)
            : "x"(d));
        double t = (now() - t0) / n;
        if (t < best_chain) best_chain = t;
        /* Independent work: 6 multiplications and 6 additions of 4 lanes
         * per iteration, in 12 independent accumulators (mul and add take
         * 3 cycles each on Zen 3, on two pipes each). */
        __m256d f = _mm256_set1_pd(seed + 1.0), g = _mm256_set1_pd(seed);
        __m256d m0 = _mm256_set1_pd(1.0), m1 = _mm256_set1_pd(2.0), m2 = _mm256_set1_pd(3.0);
        __m256d m3 = _mm256_set1_pd(4.0), m4 = _mm256_set1_pd(5.0), m5 = _mm256_set1_pd(6.0);
        __m256d a0 = _mm256_set1_pd(1.0), a1 = _mm256_set1_pd(2.0), a2 = _mm256_set1_pd(3.0);
        __m256d a3 = _mm256_set1_pd(4.0), a4 = _mm256_set1_pd(5.0), a5 = _mm256_set1_pd(6.0);
        long iters = n / 6;
        t0 = now();
        for (long i = 0; i < iters; i++) {
            m0 = _mm256_mul_pd(m0, f); a0 = _mm256_add_pd(a0, g);
            m1 = _mm256_mul_pd(m1, f); a1 = _mm256_add_pd(a1, g);
            m2 = _mm256_mul_pd(m2, f); a2 = _mm256_add_pd(a2, g);
            m3 = _mm256_mul_pd(m3, f); a3 = _mm256_add_pd(a3, g);
            m4 = _mm256_mul_pd(m4, f); a4 = _mm256_add_pd(a4, g);
            m5 = _mm256_mul_pd(m5, f); a5 = _mm256_add_pd(a5, g);
        }
        t = (now() - t0) / (iters * 12.0 * 4.0); /* seconds per double operation */
        if (t < best_peak) best_peak = t;
        double sink = x;
        sink += m0[0] + m1[0] + m2[0] + m3[0] + m4[0] + m5[0] + a0[0] + a1[0] + a2[0] + a3[0] + a4[0] + a5[0];
        if (sink == -1.0) printf("!");
    }
    double cycle = best_chain / 3.0;
    printf("dependent addsd: %.3f ns (clock about %.2f GHz at 3 cycles each)\n",
           best_chain * 1e9, 1e-9 / cycle);
    printf("4-wide mul + add, independent: %.2f GFLOP/s per thread (%.1f per cycle)\n",
           1e-9 / best_peak, cycle / best_peak);
    return 0;
}
