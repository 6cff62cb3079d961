/* The Q-learning path of dusty's training loop (dusty_cli/loop.py, which both kernels run), written in plain C
 * as a speed baseline for bench/bench.py. It is not part of dusty: it only shows what the loop costs in C.
 *
 * It runs the same episodes over the same CSR arrays (indptr, target, reward), makes the same floating-point
 * operations in the same order, and reads its random draws from `draws`, an array of raw PCG64 outputs that
 * the caller made beforehand with numpy's PCG64(seed).random_raw. So it does the kernels' work minus the
 * random generator, and its Q table and step count must equal theirs bit for bit (bench.py checks that).
 *
 * bench.py compiles it at bench time (cc -O2 -ffp-contract=off -shared -fPIC) into a temporary folder and
 * calls dusty_c_train through ctypes.
 */

#include <stdint.h>

static inline int64_t pick(uint64_t x, uint64_t k)
{
    return (int64_t)(((x >> 32) * k) >> 32);
}

/* Runs `episodes` episodes; returns the moves made (Q updates), or -1 if `draws` runs out, and stores the number
 * of draws read in *used. q (n_moves) and best (n_rooms) must start at zero; tied needs room for the largest
 * number of doors of a room. */
int64_t dusty_c_train(const int64_t *indptr, const int64_t *target, const double *reward, double *q, double *best,
                      const uint64_t *draws, int64_t n_draws, const double *alphas, const double *epsilons,
                      int64_t episodes, double gamma, int64_t max_steps, int64_t n_rooms, int64_t *tied,
                      int64_t *used)
{
    const double unit = 1.0 / 9007199254740992.0; /* 2**-53 */
    const int64_t need = 1 + 2 * max_steps;
    int64_t pos = 0, steps = 0;
    for (int64_t e = 0; e < episodes; e++) {
        if (n_draws - pos < need) {
            *used = pos;
            return -1;
        }
        const double alpha = alphas[e], epsilon = epsilons[e], keep = 1.0 - alpha;
        int64_t room = pick(draws[pos++], (uint64_t)n_rooms);
        for (int64_t step = 0; step < max_steps; step++) {
            const int64_t lo = indptr[room], k = indptr[room + 1] - lo;
            int64_t move;
            if (k == 0)
                break;
            if (epsilon >= 1.0 || (double)(draws[pos] >> 11) * unit < epsilon) {
                if (epsilon < 1.0)
                    pos++;
                move = lo + pick(draws[pos++], (uint64_t)k);
            } else {
                const double top = best[room];
                int64_t count = 0;
                pos++;
                for (int64_t i = lo; i < lo + k; i++)
                    if (q[i] == top)
                        tied[count++] = i;
                if (count == 1)
                    move = tied[0];
                else
                    move = tied[pick(draws[pos++], (uint64_t)count)];
            }
            const int64_t next = target[move];
            const double r = reward[move], old = q[move];
            const double value = keep * old + alpha * (r + gamma * best[next]);
            q[move] = value;
            const double top = best[room];
            best[room] = value > top ? value : top; /* a store either way, as dusty's loop does */
            if (value < old && old == top) {
                double m = q[lo];
                for (int64_t i = lo + 1; i < lo + k; i++)
                    if (q[i] > m)
                        m = q[i];
                best[room] = m;
            }
            steps++;
            if (r >= 1.0)
                break;
            room = next;
        }
    }
    *used = pos;
    return steps;
}
