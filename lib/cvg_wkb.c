/* cvg_wkb.c - Liouville-Green (WKB) transition matrix for a linear rate (placeholder). */
#include "cvg_int.h"

gk_status gk_cvg_wkb_phi(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4])
{
    (void)par;
    (void)h;
    (void)w0;
    (void)w1;
    (void)phi;
    return GK_E_RANGE;
}
