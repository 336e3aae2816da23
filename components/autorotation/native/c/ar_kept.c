/* autorotation native kernel: the descent kept for sampling (ar_descent_run_kept and its rows, used by
 * fmi/c/fmu_descent.c). */
#include "ar_descent_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------- the descent kept for sampling */
int ar_descent_run_kept(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
                        ArDescentResult *out, ArDescentKept **kept) {
    *kept = NULL;
    return ard_run(t, wk, r, theta, s, out, kept, 0);
}

void ard_keep_descent(ArDescentKept **kept, const Model *m, const ArRotor *rotor, const ArScenario *s,
                         Steps *store, const Segment *seg, int n_seg, ArDescentResult *out) {
    ArDescentKept *k = (ArDescentKept *)calloc(1, sizeof *k);
    if (!k) { ard_fail(out, AR_ENUMERIC, "out of memory keeping the descent (%g)", 0.); return; }
    k->m = *m;
    k->rotor = *rotor;
    k->s = *s;
    k->m.r = &k->rotor;
    k->m.s = &k->s;
    k->store = *store;
    k->store.table = NULL;
    store->steps = NULL; /* now k's */
    memcpy(k->seg, seg, sizeof k->seg);
    k->n_seg = n_seg;
    *kept = k;
}

double ar_descent_kept_end(const ArDescentKept *k) { return k && k->n_seg ? k->seg[k->n_seg - 1].t1 : NAN; }

int ar_descent_kept_row(ArDescentKept *k, double t, double *row) {
    const Segment *sg;
    double y[NY];
    int q = 0;
    if (!k || !k->n_seg || !(t >= k->seg[0].t0 && t <= k->seg[k->n_seg - 1].t1)) return AR_EINPUT;
    while (q + 1 < k->n_seg && t >= k->seg[q].t1) ++q; /* at an event's instant: the state after it */
    sg = k->seg + q;
    if (t == sg->t0) memcpy(y, sg->y0, sizeof y);
    else if (t >= sg->t1) { memcpy(y, sg->y1, sizeof y); if (sg->touchdown) y[0] = 0.; }
    else { /* the first step of the segment that ends at or after t (steps are in time order) */
        long lo = sg->k0, hi = sg->k1 - 1;
        if (hi < lo) return AR_ENUMERIC;
        while (lo < hi) {
            long mid = lo + (hi - lo) / 2;
            if (k->store.steps[mid].t_old + k->store.steps[mid].h < t) lo = mid + 1; else hi = mid;
        }
        ard_dense(k->store.steps + lo, t, y);
    }
    k->m.guess.v_i = NAN; k->m.guess.slope = 0.; /* a cold momentum root: the row is the same bits */
    k->m.oguess.v_i = NAN; k->m.oguess.slope = 0.; /* whatever rows were asked before */
    return ard_output_row(&k->m, t, y, sg->scheduled ? ard_schedule_theta(&k->s, y) : sg->theta, sg->deployed, row);
}

void ar_descent_kept_free(ArDescentKept *k) {
    if (!k) return;
    free(k->store.steps);
    free(k);
}
