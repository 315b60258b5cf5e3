/* CPU kernel of the lexicographic DP of lc_active.planning.dp (see _lex_dp there for the recursion).
 *
 * Keys are float64 values holding exact integers (or -inf for a forbidden state). Arrays are C-contiguous:
 *   keys, scratch  (S + 1, B)   row S is the padding state (-inf)
 *   first          (L1, S)      int64: the successors of state s of layer l are the states
 *                               first .. first + count - 1 of layer l + 1 (window slots 0 .. count - 1)
 *   offset         (L1 S + 1)   int64: the edges of state (l, s) are edge[offset[l S + s] ..], count of them
 *                               (count = offset[l S + s + 1] - offset[l S + s])
 *   edge           (E,)         float32 integer cost of every edge (exact: costs are below 2^24), in
 *                               (layer, state, slot) order; only real edges are stored, to keep the
 *                               table small enough to stay in cache between detector forwards
 *   rewards        (L1, R, B)   node keys of layer l (rows R of them), read through src; with
 *                               layer_stride 0 one table (R, B) serves every layer (else R * B)
 *   src            (L1, S)      int64 row of rewards[l] that state s takes, or NULL for the identity
 *   own            (L1, S)      integer cost subtracted from the reward of state s, or NULL for none
 *   slots          (L1, S, B)   int16 out: the arg-max slot (lowest slot among equal keys)
 *
 * Compiled on first use by lc_active.planning.native; plain C, no Python or torch headers.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

/* Below this many maps the vector loop does not pay (measured with gcc 12 on AVX-512). */
#define MIN_VECTOR 16

void lex_dp_backward(int64_t L1, int64_t S, int64_t B, int64_t layer_stride, double *keys, double *scratch,
                     const int64_t *first, const int64_t *offset, const float *edge, const double *rewards,
                     const int64_t *src, const double *own, int16_t *slots) {
    double *cur = keys, *next = scratch; /* cur: keys of layer l + 1 */
    for (int64_t b = 0; b < B; ++b) next[S * B + b] = -INFINITY;
    for (int64_t l = L1 - 1; l >= 0; --l) {
        const double *rew = rewards + l * layer_stride;
        for (int64_t s = 0; s < S; ++s) {
            const int64_t ls = l * S + s, n = offset[ls + 1] - offset[ls];
            const float *cost = edge + offset[ls];
            const double *restrict k = cur + first[ls] * B; /* cur and next never overlap */
            const double *r = rew + (src ? src[ls] : s) * B;
            const double o = own ? own[ls] : 0.0;
            double *restrict out = next + s * B;
            int16_t *restrict at = slots + ls * B;
            if (B < MIN_VECTOR) { /* few maps (online planning: one): scalar loops */
                for (int64_t b = 0; b < B; ++b) {
                    double best = -INFINITY;
                    int16_t slot = 0;
                    for (int64_t w = 0; w < n; ++w) {
                        const double v = k[w * B + b] - (double)cost[w];
                        if (v > best) {
                            best = v;
                            slot = (int16_t)w;
                        }
                    }
                    out[b] = best + (r[b] - o);
                    at[b] = slot;
                }
                continue;
            }
            for (int64_t b = 0; b < B; ++b) {
                out[b] = -INFINITY;
                at[b] = 0;
            }
            for (int64_t w = 0; w < n; ++w, k += B) {
                const double c = (double)cost[w];
                for (int64_t b = 0; b < B; ++b) { /* vectorised over maps */
                    const double v = k[b] - c;
                    const int better = v > out[b]; /* branch-free: compiles to vector blends */
                    at[b] = better ? (int16_t)w : at[b];
                    out[b] = better ? v : out[b];
                }
            }
            for (int64_t b = 0; b < B; ++b) out[b] += r[b] - o;
        }
        double *swap = cur;
        cur = next;
        next = swap;
    }
    if (cur != keys) memcpy(keys, cur, (size_t)(S * B) * sizeof(double));
}

/* Follow the arg-max slots from start states (B,) through the L1 layers -> path (B, L1 + 1) int64. */
void lex_dp_trace(int64_t L1, int64_t S, int64_t B, const int64_t *first, const int16_t *slots,
                  const int64_t *start, int64_t *path) {
    for (int64_t b = 0; b < B; ++b) {
        int64_t s = start[b];
        int64_t *p = path + b * (L1 + 1);
        p[0] = s;
        for (int64_t l = 0; l < L1; ++l) {
            s = first[l * S + s] + slots[(l * S + s) * B + b];
            p[l + 1] = s;
        }
    }
}
