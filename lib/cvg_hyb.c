/*
 * cvg_hyb.c - linear-rate segments with an end inside a turning-point zone (where the WKB
 * expansion is not admissible): centred Taylor pieces from the ends to closed-form zone-edge
 * anchors and a WKB piece between them (Taylor-WKB-Taylor), or, for steep ramps through both
 * turning points (no connection possible), WKB within the end regions and one Taylor piece
 * across the merged zones (WKB-Taylor-WKB). Own translation unit: its frames are not merged
 * into gki_cvg_phi_par's (worst-case stack per public call).
 */
#include "cvg_int.h"

/* Double build only: the float build propagates linear-rate segments by the Taylor series
 * alone (gki_cvg_phi_par; tools/docs/cvg-c.md, "B1 in the float build"). */
#ifndef GK_REAL_FLOAT


/* Taylor piece between a segment end (rate w there) and an anchor t away from it (t > 0:
 * later). Start (at_end = 0): Phi(0 -> t); end (at_end = 1): Phi(h + t -> h). With
 * M = Taylor(w, sign(t) c, |t|) (for t < 0 the time-reversed problem, rate w - c s, whose
 * matrix is S Phi S with S = diag(1, -1)): Phi(0 -> t) = M (t > 0) or S M S (t < 0);
 * Phi(h + t -> h) = S adj(M) S (t < 0) or adj(M) (t > 0). */
CVG_NOINLINE static gk_status taylor_piece(const cvg_par *par, gk_real w, gk_real c, gk_real t,
                                           int at_end, gk_real out[4], unsigned *n)
{
    gk_real M[4];
    gk_status st = gki_cvg_phi_taylor(par, GK_FABS(t), w, t > GK_R(0.0) ? c : -c, M, n);
    if (st != GK_OK) return st;
    if (!at_end) { /* M or S M S */
        gk_real sg = t > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
        out[0] = M[0];
        out[1] = sg * M[1];
        out[2] = sg * M[2];
        out[3] = M[3];
    } else { /* S adj(M) S or adj(M) */
        gk_real sg = t < GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0), t0 = M[0];
        out[0] = M[3];
        out[1] = sg * M[1];
        out[2] = sg * M[2];
        out[3] = t0;
    }
    return GK_OK;
}

static void mat_mul(const gk_real A[4], gk_real B[4]) /* B = A B */
{
    gk_real b0 = A[0] * B[0] + A[1] * B[2], b1 = A[0] * B[1] + A[1] * B[3];
    gk_real b2 = A[2] * B[0] + A[3] * B[2], b3 = A[2] * B[1] + A[3] * B[3];
    B[0] = b0;
    B[1] = b1;
    B[2] = b2;
    B[3] = b3;
}

/* Anchors for the start r0 of a segment r0 -> r1 (reflected frame: r0 < r1) when r0 lies in a
 * turning-point zone: points at a zone edge (|p| = e[0] oscillatory, e[1] exponential for a WKB
 * piece across a turning point, e[2], e[3] for one within a region; negative: none). For each
 * kind the nearest edge point in (r0, r1] (a forward Taylor piece), and the oscillatory edge
 * behind an oscillatory start (no growth on the detour; an exponential detour is not allowed:
 * its growth would amplify the rounding of the Taylor piece). Returns the count (<= 4). */
static unsigned anchors(gk_real r0, gk_real p0, gk_real r1, const gk_real e[4], gk_real a[4])
{
    unsigned k = 0u, kind, i;
    for (kind = 0u; kind < 2u; kind++) {
        gk_real eo = e[2u * kind], ee = e[2u * kind + 1u];
        gk_real ro = eo > GK_R(0.0) && eo < GK_R(1.0) ? GK_SQRT(GK_R(1.0) - eo) : GK_R(-1.0);
        gk_real re = ee > GK_R(0.0) ? GK_SQRT(GK_R(1.0) + ee) : GK_R(-1.0);
        gk_real pts[4], best = GK_R(0.0);
        unsigned np = 0u, found = 0u;
        if (re >= GK_R(0.0)) pts[np++] = -re;
        if (ro >= GK_R(0.0)) {
            pts[np++] = -ro;
            pts[np++] = ro;
            if (p0 > GK_R(0.0) && r0 > ro) a[k++] = ro; /* behind, oscillatory */
        }
        if (re >= GK_R(0.0)) pts[np++] = re;
        for (i = 0u; i < np; i++) {
            if (pts[i] > r0 && pts[i] <= r1 && (!found || pts[i] < best)) {
                best = pts[i];
                found = 1u;
            }
        }
        if (found) a[k++] = best;
    }
    return k;
}

/* Assign dst = (hi, lo) of the rate w + c t as an unevaluated sum. */
static void rate_at(gk_real w, gk_real c, gk_real t, gk_real *hi, gk_real *lo)
{
    gk_real d, de, l;
    cvg_two_prod(c, t, &d, &de);
    cvg_two_sum(w, d, hi, &l);
    *lo = l + de;
}

/* Segment with an end in a turning-point zone: Taylor pieces from the ends to zone-edge anchors
 * and one WKB piece between the anchors, if that needs fewer sub-steps than nd (direct Taylor,
 * 0 = beyond the cap). GK_E_RANGE: no such path (the caller runs the direct Taylor). */
#define CVG_WKB_SUBSTEPS 2u /* cost of a WKB piece in Taylor sub-steps (for the choice only) */

/* The k-th cheapest (k = 0, 1, ...) pair of anchors for a segment with an end in a
 * turning-point zone: Taylor pieces from the ends to zone-edge anchors, one WKB piece between the
 * anchors, if that needs fewer sub-steps than nd (direct Taylor; 0 = beyond the cap). Writes the
 * anchor times t[0] (from 0) and t[1] (from h); returns 0 when there is no such pair. Its own
 * function so that its candidate tables are not on the stack while the pieces are computed. */
int gki_cvg_hyb_pick(const cvg_par *par, const cvg_seg *sq, unsigned k, gk_real t[2])
{
    gk_real c = sq->c, ts, r0, r1, a0[4], a1[4];
    unsigned n0s[4], n1s[4], k0, k1, i, j, pass, last = 0u, lasti = 0u, nd = sq->nd;
    { /* block scope: the zone edges are not live (nor on the stack) while the costs are counted */
        gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
        gk_real g = sk * (GK_FABS(c) / om) / om, z = g * g;
        gk_real p0 = cvg_q(par, sq->w0) / par->o2h, p1 = cvg_q(par, sq->w1) / par->o2h;
        gk_real cz = GK_CBRT(z), e[4];
        ts = om / (sk * GK_FABS(c));
        r0 = sg * sk * (sq->w0 / om);
        r1 = sg * sk * (sq->w1 / om);
        e[0] = gki_cvg_wkb_edge(z, cz, 0, 0);
        e[1] = gki_cvg_wkb_edge(z, cz, 1, 0);
        e[2] = gki_cvg_wkb_edge(z, cz, 0, 1);
        e[3] = gki_cvg_wkb_edge(z, cz, 1, 1);
        /* candidates: zone-edge anchors, and the end itself when admissible (for some piece) */
        k0 = anchors(r0, p0, r1, e, a0);
        if (gki_cvg_wkb_adm(p0, z)) a0[k0++] = r0;
        k1 = anchors(-r1, p1, -r0, e, a1); /* the end is the start of the mirrored segment */
        for (j = 0u; j < k1; j++) a1[j] = -a1[j];
        if (gki_cvg_wkb_adm(p1, z)) a1[k1++] = r1;
    }
    for (i = 0u; i < k0; i++) {
        gk_real tt = (a0[i] - r0) * ts;
        n0s[i] =
            tt != GK_R(0.0) ? gki_cvg_taylor_count(par, GK_FABS(tt), sq->w0, tt > 0 ? c : -c) : 0u;
        if (tt != GK_R(0.0) && n0s[i] == 0u) n0s[i] = ~0u;
    }
    for (j = 0u; j < k1; j++) {
        gk_real tt = (a1[j] - r1) * ts;
        n1s[j] =
            tt != GK_R(0.0) ? gki_cvg_taylor_count(par, GK_FABS(tt), sq->w1, tt > 0 ? c : -c) : 0u;
        if (tt != GK_R(0.0) && n1s[j] == 0u) n1s[j] = ~0u;
    }
    /* k-th in the order (cost, index): k + 1 passes of a minimum search above the last one */
    for (pass = 0u; pass <= k; pass++) {
        unsigned best = ~0u, bi = 0u, idx;
        for (i = 0u; i < k0; i++) {
            for (j = 0u; j < k1; j++) {
                unsigned cst;
                idx = 4u * i + j;
                if (!(a1[j] > a0[i]) || n0s[i] == ~0u || n1s[j] == ~0u) continue;
                cst = n0s[i] + n1s[j];
                if (nd != 0u && cst + CVG_WKB_SUBSTEPS >= nd) continue;
                if (pass > 0u && (cst < last || (cst == last && idx <= lasti))) continue;
                if (cst < best || (cst == best && idx < bi)) {
                    best = cst;
                    bi = idx;
                }
            }
        }
        if (best == ~0u) return 0;
        last = best;
        lasti = bi;
    }
    t[0] = (a0[lasti / 4u] - r0) * ts;
    t[1] = (a1[lasti % 4u] - r1) * ts;
    return 1;
}

gk_status gki_cvg_hybrid(const cvg_par *par, const cvg_seg *sq, gk_real phi[4], unsigned *nsub)
{
    gk_real t[2], M[4], ah, al, bh, bl;
    unsigned k, n0 = 0u, n1 = 0u;
    gk_status st;
    /* cheapest first; a WKB piece that turns out not admissible (its own test at the rounded
     * anchor rates decides) gives way to the next candidate (at most 16 pairs). phi holds the
     * pieces on the way (scratch: it is overwritten on every path of the caller) */
    for (k = 0u; k < 16u; k++) {
        if (!gki_cvg_hyb_pick(par, sq, k, t)) break;
        rate_at(sq->w0, sq->c, t[0], &ah, &al);
        rate_at(sq->w1, sq->c, t[1], &bh, &bl);
        st = gki_cvg_wkb_piece(par, (sq->h - t[0]) + t[1], ah, al, bh, bl, sq->c, phi);
        if (st == GK_E_OVERFLOW) return st;
        if (st != GK_OK) continue;
        if (t[0] != GK_R(0.0)) {
            st = taylor_piece(par, sq->w0, sq->c, t[0], 0, M, &n0);
            if (st != GK_OK) return st;
            mat_mul(phi, M); /* M = W T0 */
        } else {
            M[0] = phi[0];
            M[1] = phi[1];
            M[2] = phi[2];
            M[3] = phi[3];
        }
        if (t[1] != GK_R(0.0)) {
            st = taylor_piece(par, sq->w1, sq->c, t[1], 1, phi, &n1);
            if (st != GK_OK) return st;
            mat_mul(phi, M); /* M = T1 W T0 */
        }
        if (!gki_cvg_phi_ok(M)) return GK_E_OVERFLOW;
        phi[0] = M[0];
        phi[1] = M[1];
        phi[2] = M[2];
        phi[3] = M[3];
        *nsub = n0 + n1;
        return GK_OK;
    }
    return GK_E_RANGE;
}

/* The plan of gki_cvg_wtw (its own frame: the edge search is not on the stack while the pieces
 * are computed): T = {t0, t1, ah, al, bh, bl} (edge times, rates there). GK_E_RANGE: no such
 * path, or not cheaper than nd. */
CVG_NOINLINE static gk_status wtw_plan(const cvg_par *par, gk_real h, gk_real w0, gk_real w1,
                                       gk_real c, unsigned nd, gk_real T[6])
{
    gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
    gk_real g = sk * (GK_FABS(c) / om) / om, z = g * g, ts = om / (sk * GK_FABS(c));
    gk_real p0 = cvg_q(par, w0) / par->o2h, p1 = cvg_q(par, w1) / par->o2h;
    gk_real r0 = sg * sk * (w0 / om), r1 = sg * sk * (w1 / om), cz = GK_CBRT(z);
    gk_real e[4], a[4], m0, m1, t0, t1;
    unsigned n;
    if (!gki_cvg_wkb_adm(p0, z) || !gki_cvg_wkb_adm(p1, z)) return GK_E_RANGE;
    /* zone edges of a piece within one region only; p = 0: no anchor behind the end, so
     * anchors() gives the nearest edge point ahead (count 1) or none */
    e[0] = GK_R(-1.0);
    e[1] = GK_R(-1.0);
    e[2] = gki_cvg_wkb_edge(z, cz, 0, 1);
    e[3] = gki_cvg_wkb_edge(z, cz, 1, 1);
    /* the edge on the end's own side of r = 0, or the end itself when it is beyond it */
    m0 = anchors(r0, GK_R(0.0), r1, e, a) == 1u ? a[0] : r0;
    if ((m0 > GK_R(0.0)) != (r0 > GK_R(0.0))) m0 = r0;
    m1 = anchors(-r1, GK_R(0.0), -r0, e, a) == 1u ? a[0] : -r1;
    if ((m1 > GK_R(0.0)) != (-r1 > GK_R(0.0))) m1 = -r1;
    m1 = -m1;
    if (!(m1 > m0) || (m0 == r0 && m1 == r1)) return GK_E_RANGE;
    t0 = m0 == r0 ? GK_R(0.0) : (m0 - r0) * ts; /* time of the first edge */
    t1 = m1 == r1 ? h : h + (m1 - r1) * ts;     /* time of the second */
    rate_at(w0, c, t0, &T[2], &T[3]);
    rate_at(w1, c, t1 - h, &T[4], &T[5]);
    n = gki_cvg_taylor_count(par, t1 - t0, T[2], c);
    if (n == 0u || (nd != 0u && n + 2u * CVG_WKB_SUBSTEPS >= nd)) return GK_E_RANGE;
    T[0] = t0;
    T[1] = t1;
    return GK_OK;
}

/* WKB - Taylor - WKB: both ends admissible, but no turning-point connection between them
 * (steep ramps: the zones of both turning points merge): WKB within the end regions up to the
 * nearest zone edges, one Taylor piece between those. GK_E_RANGE if not cheaper than nd. */
gk_status gki_cvg_wtw(const cvg_par *par, const cvg_seg *sq, gk_real phi[4], unsigned *nsub)
{
    gk_real T[6], A[4];
    unsigned nt = 0u;
    gk_status st = wtw_plan(par, sq->h, sq->w0, sq->w1, sq->c, sq->nd, T);
    if (st != GK_OK) return st;
    A[0] = GK_R(1.0);
    A[1] = GK_R(0.0);
    A[2] = GK_R(0.0);
    A[3] = GK_R(1.0);
    if (T[0] != GK_R(0.0)) {
        st = gki_cvg_wkb_piece(par, T[0], sq->w0, GK_R(0.0), T[2], T[3], sq->c, A);
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
    }
    st = gki_cvg_phi_taylor(par, T[1] - T[0], T[2], sq->c, phi, &nt);
    if (st != GK_OK) return st;
    mat_mul(phi, A); /* A = T A */
    if (T[1] != sq->h) {
        st = gki_cvg_wkb_piece(par, sq->h - T[1], T[4], T[5], sq->w1, GK_R(0.0), sq->c,
                               phi); /* phi: scratch */
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
        mat_mul(phi, A); /* A = B T A */
    }
    if (!gki_cvg_phi_ok(A)) return GK_E_OVERFLOW;
    phi[0] = A[0];
    phi[1] = A[1];
    phi[2] = A[2];
    phi[3] = A[3];
    *nsub = nt;
    return GK_OK;
}

#else
typedef int cvg_hyb_double_only; /* ISO C: no empty translation unit */
#endif
