/* test_drive_retune.c - the drive loop of a tuning-fork gyroscope built from two modules: the
 * frequency tracker (fm_track.h, one mode) follows the drive pickoff, and after every tracker
 * output the sense demodulator's reference is set to the tracked drive frequency and phase
 * (gk_tfg_demod_retune_phase). The drive frequency steps by DF inside the run
 * (phase-continuous); the sense signal is A cos + B sin of the drive phase.
 *
 * What the two designs imply (not taken from the code under test):
 *  - the tracker's reference advances at its guess F1 inside a block and the type-2 loop zeroes
 *    the block-average phase error, so the drive phase at the next sample is
 *    turns - (f - F1) (D - 1) / (2 fs) (turns, f from gk_fm_track_phase());
 *  - the demodulator's 2 f0 mixing image at 2 (F1 + DF) is attenuated by its boxcar to
 *    img = |sin(pi 2 f D/fs) / (D sin(pi 2 f/fs))| and lands at 2 DF, inside the passband.
 * The test measures the drive-phase estimate against the generator's exact phase (phi_max,
 * rad) and requires, after the loop has settled, |rate - A|, |quad - B| <= amp (1.05 img +
 * phi_max) + the arithmetic floor, and phi_max itself below 1e-3 rad. Without the retune the
 * outputs rotate at DF, and with a frequency-only retune (gk_tfg_demod_retune) they keep the
 * phase lag the loop built up in the step: both checked to be far outside the tolerance. */
#include <math.h>
#include <string.h>

#include "gyrokit/fm_track.h"
#include "gyrokit/tfg.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FS 200000.0
#define F1 10000.0
#ifndef DF
#define DF 5.0
#endif
#define DEC 20u
#define NS 30010u   /* the step, inside an output block */
#define NTOT 80000u /* 0.4 s */

/* drive phase in turns at sample i (phase-continuous step from F1 to F1 + DF at NS) */
static double drive_turns(size_t i)
{
    double c;
    if (i < NS) {
        c = F1 * (double)i / FS;
    } else {
        c = F1 * (double)NS / FS + (F1 + DF) * (double)(i - NS) / FS;
    }
    return c - floor(c);
}

/* runs the loop (retune: 0 none, 1 frequency and drive phase, 2 frequency only); *worst: largest |rate - A|, |quad - B| after settling; *phi_max: largest
 * |drive-phase estimate - exact drive phase| (rad) after settling (retune runs only) */
static void run(int retune, double *worst, double *phi_max)
{
    const double A = 0.5, B = -0.3;
    gk_fm_track_config tc;
    gk_fm_track tr;
    gk_tfg_demod_config dc;
    gk_tfg_demod d;
    size_t i;
    *worst = 0.0;
    *phi_max = 0.0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_config_default(&tc));
    tc.fs_hz = (gk_real)FS;
    tc.f_hz[0] = (gk_real)F1;
    tc.bw_hz = (gk_real)50.0;
    tc.decim = DEC;
    tc.modes = 1u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&tr, &tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_config_default(&dc));
    dc.fs_hz = (gk_real)FS;
    dc.f0_hz = (gk_real)F1;
    dc.cutoff_hz = (gk_real)100.0;
    dc.order = 4u;
    dc.decim = DEC;
    dc.retune_hz = (gk_real)20.0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &dc));
    double pc = 1.0, ps = 0.0, rc = 1.0, rs = 0.0;
    for (i = 0; i < NTOT; i++) {
        gk_real drive, sense;
        gk_fm_track_out o;
        gk_real rate, quad;
        int ready = 0;
        gk_status st;
        /* the drive phasor: exact cos/sin every 64 samples and at the step, rotated by one
         * sample's angle in between (double: the rotation's rounding, < 1e-13, is far below
         * every tolerance here; software double on an M4F makes cos/sin per sample too slow) */
        if (i % 64u == 0u || i == NS) {
            const double ph = 2.0 * M_PI * drive_turns(i);
            const double w = 2.0 * M_PI * (i < NS ? F1 : F1 + DF) / FS;
            pc = cos(ph);
            ps = sin(ph);
            rc = cos(w);
            rs = sin(w);
        } else {
            const double c2 = pc * rc - ps * rs;
            ps = ps * rc + pc * rs;
            pc = c2;
        }
        drive = (gk_real)pc;
        sense = (gk_real)(A * pc + B * ps);
        st = gk_fm_track_sample(&tr, drive, (gk_real)0.0, &o, &ready);
        TEST_ASSERT_TRUE(st >= 0);
        st = gk_tfg_demod_sample(&d, sense, &rate, &quad, &ready);
        TEST_ASSERT_TRUE(st >= 0);
        if (ready && i > NS + 20000u) { /* 0.1 s after the step: tracker and filter settled */
            const double e = fmax(fabs((double)rate - A), fabs((double)quad - B));
            if (e > *worst) *worst = e;
        }
        if (retune && (i + 1u) % DEC == 0u) {
            gk_real turns, f_hz;
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_phase(&tr, 0u, &turns, &f_hz));
            /* the tracker's reference advances at its guess F1 inside a block and the loop
             * zeroes the block-average phase error, so the drive phase at the next sample is
             * turns - (f - F1) (D - 1) / (2 fs) */
            const double drive = (double)turns - ((double)f_hz - F1) * (DEC - 1u) / (2.0 * FS);
            if (retune == 2) {
                TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_retune(&d, f_hz));
                continue;
            }
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_retune_phase(&d, f_hz, (gk_real)drive));
            if (i > NS + 20000u) {
                double pe = drive - drive_turns(i + 1u);
                pe = 2.0 * M_PI * fabs(pe - floor(pe + 0.5));
                if (pe > *phi_max) *phi_max = pe;
            }
        }
    }
}

static void test_tracker_retunes_demodulator_through_a_step(void)
{
    const double A = 0.5, B = -0.3, amp = sqrt(A * A + B * B);
    const double f2 = F1 + DF;
    const double img = fabs(sin(M_PI * 2.0 * f2 * DEC / FS) / (DEC * sin(M_PI * 2.0 * f2 / FS)));
#ifdef GK_REAL_FLOAT
    const double floor_rel = 1e-4;
#else
    const double floor_rel = 1e-9;
#endif
    double worst, phi_max, worst_fixed, worst_freq_only, unused, tol;
    run(1, &worst, &phi_max);
    run(0, &worst_fixed, &unused);
    run(2, &worst_freq_only, &unused);
    tol = amp * (1.05 * img + phi_max + floor_rel);
    TEST_ASSERT_TRUE_MESSAGE(phi_max <= 1e-3, "tracked drive phase within 1 mrad");
    TEST_ASSERT_TRUE_MESSAGE(worst <= tol, "rate/quad follow the drive through the step");
    /* without the retune the reference slips by DF turns per second: far outside tol */
    TEST_ASSERT_TRUE(worst_fixed > 10.0 * tol);
    /* frequency-only retune: continuous, but the loop's phase lag of the step stays */
    TEST_ASSERT_TRUE(worst_freq_only > 10.0 * tol);
}

/* Bad arguments of both retune calls: a clear status and the instance unchanged. */
static void test_retune_bad_arguments_change_nothing(void)
{
    gk_tfg_demod_config dc;
    gk_tfg_demod d, keep, zero, zero_copy;
    const gk_real bad[3] = {(gk_real)NAN, (gk_real)INFINITY, (gk_real)-INFINITY};
    int k;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_config_default(&dc));
    dc.fs_hz = (gk_real)FS;
    dc.f0_hz = (gk_real)F1;
    dc.decim = DEC;
    dc.retune_hz = (gk_real)20.0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &dc));
    keep = d;
    memset(&zero, 0, sizeof zero);
    memset(&zero_copy, 0, sizeof zero_copy);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_retune_phase(NULL, (gk_real)F1, (gk_real)0.0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT,
                          gk_tfg_demod_retune_phase(&zero, (gk_real)F1, (gk_real)0.0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_retune(&zero, (gk_real)F1));
    for (k = 0; k < 3; k++) {
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_retune_phase(&d, bad[k], (gk_real)0.0));
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_retune_phase(&d, (gk_real)F1, bad[k]));
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_retune(&d, bad[k]));
    }
    /* outside the retune range of the configuration, and outside (0, fs/2) */
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                          gk_tfg_demod_retune_phase(&d, (gk_real)(F1 + 21.0), (gk_real)0.25));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                          gk_tfg_demod_retune_phase(&d, (gk_real)(F1 - 21.0), (gk_real)0.25));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune_phase(&d, (gk_real)-1.0, (gk_real)0.0));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune_phase(&d, (gk_real)FS, (gk_real)0.0));
    TEST_ASSERT_EQUAL_MEMORY(&keep, &d, sizeof d);
    TEST_ASSERT_EQUAL_MEMORY(&zero_copy, &zero, sizeof zero); /* NOT_INIT wrote nothing */
    /* accepted: any finite phase (reduced modulo 1 turn) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_retune_phase(&d, (gk_real)F1, (gk_real)-1e6));
    TEST_ASSERT_EQUAL_INT(GK_OK,
                          gk_tfg_demod_retune_phase(&d, (gk_real)(F1 + 20.0), (gk_real)3.75));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_tracker_retunes_demodulator_through_a_step);
    RUN_TEST(test_retune_bad_arguments_change_nothing);
    return UNITY_END();
}
