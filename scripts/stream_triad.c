// STREAM-like memory bandwidth of this machine: copy (c = a), triad (a = b + s*c) and a
// read-mostly kernel (sum of a), on arrays far larger than the caches, with OpenMP.
// Build and run: gcc -O3 -march=native -fopenmp scripts/stream_triad.c -o /tmp/stream && \
//   OMP_NUM_THREADS=1 /tmp/stream && OMP_NUM_THREADS=2 /tmp/stream
// Bytes are counted as STREAM does (copy 16, triad 24 bytes per element), i.e. without the
// write-allocate read of the destination; with it, copy moves 24 and triad 32 bytes per element.
#include <stdio.h>
#include <stdlib.h>
#include <omp.h>
#define N (40L * 1000 * 1000)
int main(void) {
  double *a = malloc(N * 8), *b = malloc(N * 8), *c = malloc(N * 8);
  #pragma omp parallel for schedule(static)
  for (long i = 0; i < N; i++) { a[i] = 1.0; b[i] = 2.0; c[i] = 0.5; }
  double best_copy = 1e30, best_triad = 1e30, best_read = 1e30, s = 0.0;
  for (int r = 0; r < 10; r++) {
    double t = omp_get_wtime();
    #pragma omp parallel for schedule(static)
    for (long i = 0; i < N; i++) c[i] = a[i];
    t = omp_get_wtime() - t; if (t < best_copy) best_copy = t;
    t = omp_get_wtime();
    #pragma omp parallel for schedule(static)
    for (long i = 0; i < N; i++) a[i] = b[i] + 3.0 * c[i];
    t = omp_get_wtime() - t; if (t < best_triad) best_triad = t;
    t = omp_get_wtime();
    double sum = 0.0;
    #pragma omp parallel for schedule(static) reduction(+:sum)
    for (long i = 0; i < N; i += 8) {
      // eight independent partial sums: bandwidth-bound, not bound by the latency of one add
      double p0 = a[i], p1 = a[i + 1], p2 = a[i + 2], p3 = a[i + 3];
      p0 += a[i + 4]; p1 += a[i + 5]; p2 += a[i + 6]; p3 += a[i + 7];
      sum += (p0 + p1) + (p2 + p3);
    }
    t = omp_get_wtime() - t; if (t < best_read) best_read = t;
    s += sum;
  }
  printf("threads %d: copy %.1f GB/s, triad %.1f GB/s, read %.1f GB/s (check %g)\n",
         omp_get_max_threads(), 16.0 * N / best_copy / 1e9, 24.0 * N / best_triad / 1e9,
         8.0 * N / best_read / 1e9, s);
  return 0;
}
