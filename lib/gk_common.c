/* gk_common.c - status strings and build identification. */
#include "gyrokit/gk_common.h"
#include "gk_internal.h"

const char *gk_status_str(gk_status status)
{
    switch (status) {
    case GK_OK:
        return "ok";
    case GK_W_DEAD_ZONE:
        return "warning: inside the sensitivity dead zone";
    case GK_W_SATURATED:
        return "warning: output saturated";
    case GK_W_NOT_SETTLED:
        return "warning: filter not settled";
    case GK_E_NULL:
        return "error: NULL pointer argument";
    case GK_E_INVALID:
        return "error: invalid argument (NaN, Inf or malformed)";
    case GK_E_RANGE:
        return "error: argument out of range";
    case GK_E_CONFIG:
        return "error: impossible or inconsistent configuration";
    case GK_E_NOT_INIT:
        return "error: instance not initialised";
    case GK_E_NUMERIC:
        return "error: numerical failure";
    case GK_E_OVERFLOW:
        return "error: result overflows the real type";
    case GK_E_NO_SOLUTION:
        return "error: no admissible input explains the measurements";
    case GK_E_CRITICAL:
        return "error: beyond the critical point";
    case GK_E_DLC:
        return "error: wrong frame data length";
    case GK_E_CRC:
        return "error: frame CRC mismatch";
    case GK_E_COUNTER:
        return "error: alive counter out of sequence";
    case GK_E_ID:
        return "error: unexpected frame identifier";
    case GK_E_BUFFER:
        return "error: output buffer too small";
    case GK_E_ALIAS:
        return "error: argument overlaps storage it must not";
    default:
        return "error: unknown status code";
    }
}

const char *gk_version(void) { return GK_VERSION_STRING; }

const char *gk_real_name(void) { return GK_REAL_NAME; }

int gk_real_size(void) { return (int)sizeof(gk_real); }

/* round(f/fs * 2^64) for 0 < f < fs/2, computed exactly from the binary mantissas. */
uint64_t gki_phase_increment(gk_real f, gk_real fs)
{
    int ef = 0, es = 0, k, nbits;
    const int mant = GK_REAL_IS_FLOAT ? 24 : 53;
    gk_real mf = GK_FREXP(f, &ef), ms = GK_FREXP(fs, &es);
    uint64_t M0 = (uint64_t)GK_LDEXP(mf, mant);
    uint64_t Ms = (uint64_t)GK_LDEXP(ms, mant);
    uint64_t q, rem;
    /* f/fs = (M0/Ms) * 2^(ef-es); want floor(M0/Ms * 2^(64+ef-es+1)) then round. */
    nbits = 64 + ef - es + 1;
    if (nbits < 0) return 0u;
    q = M0 / Ms;
    rem = M0 % Ms;
    for (k = 0; k < nbits && k < 66; k++) {
        rem <<= 1;
        q <<= 1;
        if (rem >= Ms) {
            rem -= Ms;
            q |= 1u;
        }
    }
    return (q >> 1) + (q & 1u);
}
