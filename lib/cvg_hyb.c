/*
 * cvg_hyb.c - plans of the linear-rate segments with an end inside a turning-point zone (where
 * the WKB expansion is not admissible): the anchor pairs of Taylor-WKB-Taylor (centred Taylor
 * pieces from the ends to closed-form zone-edge anchors, a WKB piece between them) and, for
 * steep ramps through both turning points (no connection possible), the zone edges of
 * WKB-Taylor-WKB (WKB within the end regions, one Taylor piece across the merged zones).
 * gki_cvg_phi_par runs the pieces of a plan; a plan call returns before any piece runs, so its
 * frame never lies under one (worst-case stack per public call).
 */
#include "cvg_int.h"

/* Double build only: the float build propagates linear-rate segments by the Taylor series
 * alone (gki_cvg_phi_par; tools/docs/cvg-c.md, "B1 in the float build"). */
#ifndef GK_REAL_FLOAT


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

#define CVG_WKB_SUBSTEPS 2u /* cost of a WKB piece in Taylor sub-steps (for the choice only) */

/* The k-th cheapest (k = 0, 1, ...) pair of anchors for a segment with an end in a
 * turning-point zone: Taylor pieces from the ends to zone-edge anchors, one WKB piece between the
 * anchors, if that needs fewer sub-steps than nd (direct Taylor; 0 = beyond the cap). Writes the
 * anchor times t[0] (from 0) and t[1] (from h); returns 0 when there is no such pair. Its own
 * function so that it is not on the stack while the pieces are computed; the candidate anchors
 * go to the caller's scratch a0, a1 (4 reals each, overwritten; not in this frame while the
 * counts run: worst-case stack). */
int gki_cvg_hyb_pick(const cvg_par *par, const cvg_seg *sq, unsigned k, gk_real t[2], gk_real a0[4],
                     gk_real a1[4])
{
    gk_real c = sq->c, ts, r0, r1;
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

/* Plan of the WKB - Taylor - WKB path (steep ramps through both turning points: both ends
 * admissible, but the zones of the two turning points merge, so no connection between them):
 * WKB within the end regions up to the nearest zone edges, one Taylor piece between those.
 * Writes the edge times T = {t0, t1} (from the start; t0 = 0 / t1 = h: no WKB piece there).
 * GK_E_RANGE: no such path, or not cheaper than nd. */
gk_status gki_cvg_wtw_plan(const cvg_par *par, const cvg_seg *sq, gk_real T[2])
{
    gk_real h = sq->h, w0 = sq->w0, w1 = sq->w1, c = sq->c;
    gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
    gk_real g = sk * (GK_FABS(c) / om) / om, z = g * g, ts = om / (sk * GK_FABS(c));
    gk_real p0 = cvg_q(par, w0) / par->o2h, p1 = cvg_q(par, w1) / par->o2h;
    gk_real r0 = sg * sk * (w0 / om), r1 = sg * sk * (w1 / om), cz = GK_CBRT(z);
    gk_real e[4], a[4], m0, m1, t0, t1, ah, al;
    unsigned n, nd = sq->nd;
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
    cvg_rate_at(w0, c, t0, &ah, &al);
    n = gki_cvg_taylor_count(par, t1 - t0, ah, c);
    if (n == 0u || (nd != 0u && n + 2u * CVG_WKB_SUBSTEPS >= nd)) return GK_E_RANGE;
    T[0] = t0;
    T[1] = t1;
    return GK_OK;
}

#else
typedef int cvg_hyb_double_only; /* ISO C: no empty translation unit */
#endif
