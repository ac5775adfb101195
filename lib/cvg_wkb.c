/*
 * cvg_wkb.c - Liouville-Green (WKB) transition matrices of y'' + q(t) y = 0 for a linear rate,
 * q = w^2 - kappa W(t)^2, in the oscillatory (q > 0) and the exponential (q < 0) regions and
 * across turning points (q = 0) by the Airy connection of the two expansions.
 *
 * Dimensionless: tau = w t, r = sqrt(kappa) W/w, p = 1 - r^2 = q/w^2, g = sqrt(kappa) c/w^2
 * (dr/dtau = g; g > 0 after the reflection r -> -r, which leaves q unchanged), z = g^2,
 * zeta = z/p^3 (signed). Phase derivative (tau units) wt = |p|^(1/2) f with
 *   f = 1 + sum_n zeta^n P_n(p),  P_1 = (5 - 3p)/8, ...,
 * the same series on both sides of a turning point (y = wt^(-1/2) e^(+-i phi) and
 * y = wt^(-1/2) e^(+-phi) lead to the same equation f^2 = 1 + (z/p) G(f)); P_n to n = 10 were
 * derived in exact rational arithmetic order by order (p'^2 = 4 z (1 - p), p'' = -2 z make every
 * term a function of p). D_n = p P_n' - 3n P_n gives dwt/dp = |p|^(1/2) (f + 2 sum zeta^n D_n)/(2p).
 * Phase: (1/g) int |p|^(1/2) zeta^n P_n dr = r |p|^(1/2) (g/p^2) zeta^(n-1) T_n(p) from
 *   int |p|^(1/2) p^-(j+1) dr = [r |p|^(1/2) p^-j + (2j-2) int |p|^(1/2) p^-j dr]/(2j-1)
 * (valid for either sign of p; every term of the corrections is r |p|^(1/2) times powers of 1/p,
 * so its finite part at the turning point p = 0 is zero).
 *
 * Turning point (tp) at r = +-1: with the phase measured from the tp (finite part),
 * Theta = (1/g) |int_tp^r wt dr| on the oscillatory side and Xi likewise on the exponential side,
 * the solution recessive into the exponential region and its companion are
 *   y_A = A cos(Theta - pi/4)  <->  (1/2) A e^-Xi,    y_B = -A sin(Theta - pi/4)  <->  A e^Xi
 * (the Airy connection, A = wt^(-1/2); both Wronskians are +-1). Two turning points (the
 * segment crosses the whole well): the tp-normalised oscillatory bases differ by the reflection
 * C(beta), beta = pi/(2g) - pi/2 (int_-1^1 sqrt(1-r^2) dr = pi/2; the corrections' finite parts
 * vanish). Phi = Y(end) Y(start)^-1 in every case; no normalisation constant enters.
 *
 * Order selection per end: the first omitted terms, bounded on intervals of p with
 * m = max(1, |p|): amplitude (|zeta| m)^n BA_n, phase from the tp (|zeta| m^3)^(n-1/2) BT_n.
 * Within one region the phase error is the difference of the two ends' tails:
 * min(ph0 + ph1, (1 + Theta) max(amp0, amp1)).
 */
#include "cvg_int.h"

/* Double build only: the float build propagates linear-rate segments by the Taylor series
 * alone (gki_cvg_phi_par; tools/docs/cvg-c.md, "B1 in the float build"). */
#ifndef GK_REAL_FLOAT

#define WKB_TOL_E GK_R(1e-14)
#define WKB_TOL_P GK_R(1e-13)
#define WKB_NMAX 9u
#define WKB_ZP wkb_ZP_double
#define WKB_FS wkb_FS_double
#define WKB_FC wkb_FC_double
#define WKB_ES wkb_ES_double
#define WKB_EC wkb_EC_double
#define WKB_HTMAX GK_R(1e300)
#define WKB_EPS GK_R(2.3e-16)
#define WKB_NIV 8u
/* pi/4 and pi/2 */
#define WKB_PIO4 GK_R(0.78539816339744830962)
#define WKB_PIO2 GK_R(1.57079632679489661923)

/* Tables (generated from the exact rationals, rounded once): P_n, D_n (lowest power first),
 * T_n (degree 3n - 2), n = 1..9; BA, BT: bounds of the first omitted terms on the intervals
 * of p (0,1/8], (1/8,1/2], (1/2,1], [-1/8,0), [-1/2,-1/8), [-2,-1/2), [-8,-2), (-inf,-8),
 * index [interval][n-1], n = 1..10. Zone edges (n = NMAX + 1): with ZA = (TOL_E/BA_n)^(1/n),
 * ZP = (TOL_P/(2 BT_n))^(1/(n-1/2)) (turning-point connection) and ZS = (TOL_P/(1024 BA_n))^(1/n)
 * (a piece within one region, phase <= 1023): EC = min(ZA, ZP)^(-1/3), ES = ZS^(-1/3) (edge
 * |p| = z^(1/3) E on |p| <= 1), FC = ZA^(-1/2), FS = ZS^(-1/2) (|p| = z^(1/2) F on |p| > 1,
 * where a connection also needs z <= ZP). */
static const gk_real wkb_P[54] = {
    GK_R(0.625),
    GK_R(-0.375),
    GK_R(-8.6328125),
    GK_R(10.359375),
    GK_R(-2.3203125),
    GK_R(404.4189453125),
    GK_R(-727.9541015625),
    GK_R(377.4287109375),
    GK_R(-48.9638671875),
    GK_R(-39124.49722290039),
    GK_R(93898.79333496094),
    GK_R(-76681.4320678711),
    GK_R(23944.011108398438),
    GK_R(-2121.9908752441406),
    GK_R(6421968.924999237),
    GK_R(-19265906.77499771),
    GK_R(21496648.874015808),
    GK_R(-10845488.010566711),
    GK_R(2350780.8708457947),
    GK_R(-155502.44594192505),
    GK_R(-1601920194.1311657),
    GK_R(5766912698.872196),
    GK_R(-8162048438.010053),
    GK_R(5715150795.703391),
    GK_R(-2032094724.2404468),
    GK_R(331174389.4824643),
    GK_R(-17286447.871318102),
    GK_R(565122816778.7173),
    GK_R(-2373515830470.613),
    GK_R(4070686441025.162),
    GK_R(-3653362960258.7393),
    GK_R(1822225727808.4697),
    GK_R(-491886881363.73975),
    GK_R(63452904368.10921),
    GK_R(-2715127928.5864387),
    GK_R(-267960201731266.3),
    GK_R(1286208968310078.2),
    GK_R(-2591537101593841.0),
    GK_R(2839298339631823.5),
    GK_R(-1829177473366002.2),
    GK_R(697942137825971.5),
    GK_R(-150087378519525.75),
    GK_R(15884991127004.61),
    GK_R(-572885806056.2632),
    GK_R(1.6441631288555366e+17),
    GK_R(-8.878480895819898e+17),
    GK_R(2.0551389614802204e+18),
    GK_R(-2.6598374084716503e+18),
    GK_R(2.1038803675589148e+18),
    GK_R(-1.0429317190517668e+18),
    GK_R(3.1879295355905395e+17),
    GK_R(-5.6492043356057576e+16),
    GK_R(5037101359223765.0),
    GK_R(-156369735781715.75),
};
static const unsigned char wkb_P_off[WKB_NMAX + 1u] = {0, 2, 5, 9, 14, 20, 27, 35, 44, 54};
static const gk_real wkb_D[54] = {
    GK_R(-1.875),
    GK_R(0.75),
    GK_R(51.796875),
    GK_R(-51.796875),
    GK_R(9.28125),
    GK_R(-3639.7705078125),
    GK_R(5823.6328125),
    GK_R(-2642.0009765625),
    GK_R(293.783203125),
    GK_R(469493.9666748047),
    GK_R(-1032886.7266845703),
    GK_R(766814.3206787109),
    GK_R(-215496.09997558594),
    GK_R(16975.927001953125),
    GK_R(-96329533.87498856),
    GK_R(269722694.84996796),
    GK_R(-279456435.3622055),
    GK_R(130145856.12680054),
    GK_R(-25858589.57930374),
    GK_R(1555024.4594192505),
    GK_R(28834563494.360985),
    GK_R(-98037515880.82735),
    GK_R(130592775008.16084),
    GK_R(-85727261935.55087),
    GK_R(28449326139.366257),
    GK_R(-4305267063.272036),
    GK_R(207437374.45581722),
    GK_R(-11867579152353.062),
    GK_R(47470316609412.25),
    GK_R(-77343042379478.08),
    GK_R(65760533284657.305),
    GK_R(-30977837372743.984),
    GK_R(7870190101819.836),
    GK_R(-951793565521.6382),
    GK_R(38011791000.21014),
    GK_R(6431044841550391.0),
    GK_R(-2.95828062711318e+16),
    GK_R(5.7013816235064504e+16),
    GK_R(-5.962526513226829e+16),
    GK_R(3.658354946732005e+16),
    GK_R(-1.3260900618693458e+16),
    GK_R(2701572813351463.5),
    GK_R(-270044849159078.34),
    GK_R(9166172896900.21),
    GK_R(-4.439240447909949e+18),
    GK_R(2.3084050329131737e+19),
    GK_R(-5.137847403700551e+19),
    GK_R(6.383609780331961e+19),
    GK_R(-4.838924845385504e+19),
    GK_R(2.2944497819138867e+19),
    GK_R(-6.694652024740133e+18),
    GK_R(1.1298408671211516e+18),
    GK_R(-9.570492582525154e+16),
    GK_R(2814655244070883.5),
};
static const gk_real wkb_T[126] = {
    GK_R(0.20833333333333334),    GK_R(0.041666666666666664),   GK_R(-0.9592013888888888),
    GK_R(0.3836805555555556),     GK_R(-0.0036458333333333334), GK_R(-0.004861111111111111),
    GK_R(-0.009722222222222222),  GK_R(26.961263020833332),     GK_R(-26.961263020833332),
    GK_R(4.8994140625),           GK_R(0.003363715277777778),   GK_R(0.0038442460317460315),
    GK_R(0.004613095238095238),   GK_R(0.006150793650793651),   GK_R(0.012301587301587301),
    GK_R(-1863.07129632859),      GK_R(2980.9140741257443),     GK_R(-1354.4105137416295),
    GK_R(151.56285923549106),     GK_R(-0.008526611328125),     GK_R(-0.0093017578125),
    GK_R(-0.010335286458333334),  GK_R(-0.011811755952380952),  GK_R(-0.014174107142857143),
    GK_R(-0.018898809523809523),  GK_R(-0.037797619047619045),  GK_R(237850.70092589766),
    GK_R(-523271.54203697486),    GK_R(388614.42891862657),     GK_R(-109331.93211223462),
    GK_R(8639.06466321592),       GK_R(0.04223505655924479),    GK_R(0.045050726996527776),
    GK_R(0.048516167534722224),   GK_R(0.05292672821969697),    GK_R(0.0588074757996633),
    GK_R(0.06720854377104377),    GK_R(0.08065025252525253),    GK_R(0.10753367003367004),
    GK_R(0.21506734006734007),    GK_R(-48543036.1857929),      GK_R(135920501.3202201),
    GK_R(-140842530.97942927),    GK_R(65613330.67701376),      GK_R(-13045925.06552356),
    GK_R(785747.3004303875),      GK_R(-0.3458023608676971),    GK_R(-0.36400248512389166),
    GK_R(-0.3854143960135324),    GK_R(-0.4111086890811012),    GK_R(-0.44273243439503207),
    GK_R(-0.48298083752185317),   GK_R(-0.5366453750242812),    GK_R(-0.61330900002775),
    GK_R(-0.7359708000333001),    GK_R(-0.9812944000444),       GK_R(-1.9625888000888),
    GK_R(14490328635.351725),     GK_R(-49267117360.19587),     GK_R(65630577601.66031),
    GK_R(-43088585509.16026),     GK_R(14302935210.172297),     GK_R(-2165476726.1576157),
    GK_R(104428001.322073),       GK_R(4.231498370567958),      GK_R(4.415476560592651),
    GK_R(4.625737349192302),      GK_R(4.8691972096761065),     GK_R(5.155620574951172),
    GK_R(5.49932861328125),       GK_R(5.922353891225962),      GK_R(6.460749699519231),
    GK_R(7.178610777243589),      GK_R(8.204126602564102),      GK_R(9.844951923076923),
    GK_R(13.126602564102564),     GK_R(26.253205128205128),     GK_R(-5954671149583.695),
    GK_R(23818684598334.78),      GK_R(-38808593864970.25),     GK_R(32998835513667.008),
    GK_R(-15546533076936.646),    GK_R(3950484201607.206),      GK_R(-477906535299.4163),
    GK_R(19096193465.267303),     GK_R(-72.35324537800625),     GK_R(-75.0329952068213),
    GK_R(-78.03431501509415),     GK_R(-81.42711132009823),     GK_R(-85.30459281153149),
    GK_R(-89.79430822266472),     GK_R(-95.07632635340971),     GK_R(-101.41474811030369),
    GK_R(-109.21588258032705),    GK_R(-119.1445991785386),     GK_R(-132.382887976154),
    GK_R(-151.29472911560458),    GK_R(-181.5536749387255),     GK_R(-242.07156658496731),
    GK_R(-484.14313316993463),    GK_R(3223849272265758.0),     GK_R(-1.4829706652422488e+16),
    GK_R(2.8581128556679596e+16), GK_R(-2.989123321920864e+16), GK_R(1.834107223055197e+16),
    GK_R(-6648943545575221.0),    GK_R(1354749018872951.2),     GK_R(-135448125375281.81),
    GK_R(4599109877531.999),      GK_R(1647.6422970173353),     GK_R(1700.7920485340237),
    GK_R(1759.4400502076107),     GK_R(1824.6044965115962),     GK_R(1897.58867637206),
    GK_R(1980.0925318664974),     GK_R(2074.3826524315687),     GK_R(2183.5606867700726),
    GK_R(2312.005433050665),      GK_R(2466.139128587376),      GK_R(2655.8421384787125),
    GK_R(2897.282332885868),      GK_R(3219.2025920954093),     GK_R(3679.0886766804674),
    GK_R(4414.906412016561),      GK_R(5886.541882688748),      GK_R(11773.083765377496),
};
static const unsigned char wkb_T_off[WKB_NMAX + 1u] = {0, 2, 7, 15, 26, 40, 57, 77, 100, 126};
static const gk_real wkb_BA[80] = {
    GK_R(1.96875),
    GK_R(54.38671875),
    GK_R(3821.759033203125),
    GK_R(492968.6650085449),
    GK_R(101146010.56873798),
    GK_R(30276291669.079037),
    GK_R(12460958109970.717),
    GK_R(6752597083627911.0),
    GK_R(4.661202470305447e+18),
    GK_R(3.9932581697322804e+21),
    GK_R(1.8703125),
    GK_R(47.7406494140625),
    GK_R(3100.150069999695),
    GK_R(369545.24595765176),
    GK_R(70069417.29130398),
    GK_R(19382753356.620712),
    GK_R(7372220576594.156),
    GK_R(3691922175787356.5),
    GK_R(2.355130586481547e+18),
    GK_R(1.8645760714060593e+21),
    GK_R(1.5750000000000002),
    GK_R(29.629687500000003),
    GK_R(1419.3180175781251),
    GK_R(124822.07476501465),
    GK_R(17463212.139508296),
    GK_R(3564619864.052808),
    GK_R(1000504033612.6603),
    GK_R(369751699566745.7),
    GK_R(1.7406841704369494e+17),
    GK_R(1.0170444280001736e+20),
    GK_R(2.0671875),
    GK_R(61.3373291015625),
    GK_R(4630.058653450013),
    GK_R(641561.8824349076),
    GK_R(141405525.70915955),
    GK_R(45469492909.40073),
    GK_R(20103404038125.348),
    GK_R(1.1702815694088444e+16),
    GK_R(8.677993116254264e+18),
    GK_R(7.986396108982475e+21),
    GK_R(2.3625000000000003),
    GK_R(84.01640625),
    GK_R(7611.250561523438),
    GK_R(1265920.864027405),
    GK_R(334937377.4454092),
    GK_R(129289950948.03085),
    GK_R(68623581317096.09),
    GK_R(4.795800740788384e+16),
    GK_R(4.2693577601595015e+19),
    GK_R(4.717050686936013e+22),
    GK_R(2.756210625),
    GK_R(118.5150561571758),
    GK_R(13018.51746256907),
    GK_R(2626578.1494064205),
    GK_R(843151703.3345863),
    GK_R(394922378122.64087),
    GK_R(254363680625867.7),
    GK_R(2.157234507452766e+17),
    GK_R(2.33059614892052e+20),
    GK_R(3.125022517106551e+23),
    GK_R(1.771875),
    GK_R(50.535351562500004),
    GK_R(3701.9463684082034),
    GK_R(498625.859457779),
    GK_R(106911844.2659015),
    GK_R(33457799599.10069),
    GK_R(14400884751339.012),
    GK_R(8162735255661294.0),
    GK_R(5.894521274877501e+18),
    GK_R(5.283306649406484e+21),
    GK_R(1.03359375),
    GK_R(17.39344482421875),
    GK_R(758.2433403968811),
    GK_R(60927.71233292074),
    GK_R(7807254.546528586),
    GK_R(1462164271.2094538),
    GK_R(377016338448.0853),
    GK_R(128118039042175.48),
    GK_R(5.549759986010296e+16),
    GK_R(2.985175739009912e+19),
};
static const gk_real wkb_BT[80] = {
    GK_R(0.21875000000000003),    GK_R(1.0071614583333333),     GK_R(28.309326171875),
    GK_R(1956.2248611450195),     GK_R(249743.23597219255),     GK_R(50970187.99508255),
    GK_R(15214845067.119312),     GK_R(6252404707062.88),       GK_R(3385041735879046.0),
    GK_R(2.3352386957498716e+18), GK_R(0.20973743554767996),    GK_R(0.8950752215015709),
    GK_R(23.246028209001953),     GK_R(1484.3995479050625),     GK_R(175125.98248792408),
    GK_R(33029555.879457336),     GK_R(9111422027.804596),      GK_R(3460184744543.7896),
    GK_R(1731213885366132.2),     GK_R(1.1037051951158716e+18), GK_R(0.17014756922301302),
    GK_R(0.5713155785520451),     GK_R(10.919005901634915),     GK_R(513.9862839894002),
    GK_R(44727.39565768672),      GK_R(6223738.9586196635),     GK_R(1266814972.718143),
    GK_R(355005785987.9661),      GK_R(131073662536699.61),     GK_R(6.166793713464039e+16),
    GK_R(0.22621892726241502),    GK_R(1.1217243601332516),     GK_R(33.86514713480326),
    GK_R(2513.7661504412945),     GK_R(344740.8197027642),      GK_R(75580925.17478046),
    GK_R(24236092858.092182),     GK_R(10698982858903.629),     GK_R(6222437669508236.0),
    GK_R(4.6113644470117484e+18), GK_R(0.2411216465552191),     GK_R(1.481391116023627),
    GK_R(53.582275657954625),     GK_R(4772.378245498984),      GK_R(785537.6885859986),
    GK_R(206728711.83284885),     GK_R(79577655029.52557),      GK_R(42172167985546.35),
    GK_R(2.944478462479758e+16),  GK_R(2.6196787707968557e+19), GK_R(0.24748737335728635),
    GK_R(2.006654203168468),      GK_R(87.32703881059302),      GK_R(9428.679355977714),
    GK_R(1882302.5892528233),     GK_R(600967382.7363455),      GK_R(280692502711.9348),
    GK_R(180505932049683.25),     GK_R(1.5294062397995066e+17), GK_R(1.6513037062537347e+20),
    GK_R(0.08037388218507303),    GK_R(0.14931960299695599),    GK_R(0.9965102745821366),
    GK_R(18.192992225044595),     GK_R(604.4199186542531),      GK_R(32232.84164250701),
    GK_R(2514308.1596792024),     GK_R(270119181.14971435),     GK_R(38240146161.35934),
    GK_R(6899223512799.087),      GK_R(0.04374999803124999),    GK_R(0.01130967184242178),
    GK_R(0.012916666666666675),   GK_R(0.03988456578222557),    GK_R(0.22582070707070726),
    GK_R(2.061204618465172),      GK_R(27.565865384615417),     GK_R(508.3559955954857),
    GK_R(12361.737953646385),     GK_R(383268.11228906247),
};
/* double: TOL_E = 1e-14, TOL_P = 1e-13, NMAX = 9 */
static const gk_real wkb_EC_double[8] = {
    GK_R(15.371311121964128), GK_R(14.986009499243),    GK_R(13.601224137141848),
    GK_R(15.730590594209794), GK_R(16.68997494688522),  GK_R(17.775770657007612),
    GK_R(15.515419675481757), GK_R(13.056667066055452),
};
static const gk_real wkb_ES_double[8] = {
    GK_R(17.935806566708237), GK_R(17.486222577409478), GK_R(15.870404499564106),
    GK_R(18.35502696153711),  GK_R(19.474471622840294), GK_R(20.741417667533224),
    GK_R(18.103957684071737), GK_R(15.23499544343079),
};
static const gk_real wkb_FC_double[8] = {
    GK_R(60.26516770433988), GK_R(58.01349168327676), GK_R(50.16109359212958),
    GK_R(62.39036729154837), GK_R(68.18416511872525), GK_R(74.94499889742796),
    GK_R(61.11464465172799), GK_R(47.17897433768101),
};
static const gk_real wkb_FS_double[8] = {
    GK_R(75.95937230746256), GK_R(73.12131669897543), GK_R(63.22400366007212),
    GK_R(78.63801459490135), GK_R(85.94062840969711), GK_R(94.46211287025335),
    GK_R(77.03006933148518), GK_R(59.46528340187563),
};
static const gk_real wkb_ZP_double[8] = {
    GK_R(0.0004638558346488846),  GK_R(0.0005019308461485837),  GK_R(0.0006800125117765067),
    GK_R(0.00043179534234903487), GK_R(0.00035963791390452546), GK_R(0.0002962779071942684),
    GK_R(0.0017718988456163843),  GK_R(0.010283819713503995),
};

/* sum over i of |t_(n,i)| (the rounding of the T_n form at |p| >= 1 is below eps times
 * sum_n g^(2n-1) TS_n), and the 8-point Gauss-Legendre rule (nodes +-x, weights w) */
static const gk_real wkb_TS[9] = {
    GK_R(0.2525),
    GK_R(1.3747222222222222),
    GK_R(59.44073567708333),
    GK_R(6413.570285272508),
    GK_R(1280385.4705194402),
    GK_R(408798589.5781622),
    GK_R(190939943641.3057),
    GK_R(122790553187322.14),
    GK_R(1.0404083702819264e+17),
};
static const gk_real wkb_gl_x[4] = {
    GK_R(0.1834346424956498),
    GK_R(0.525532409916329),
    GK_R(0.7966664774136267),
    GK_R(0.9602898564975363),
};
static const gk_real wkb_gl_w[4] = {
    GK_R(0.362683783378362),
    GK_R(0.31370664587788727),
    GK_R(0.22238103445337448),
    GK_R(0.10122853629037626),
};

static gk_real poly(const gk_real *c, unsigned n, gk_real p)
{
    gk_real r = c[n - 1];
    unsigned i;
    for (i = n - 1; i > 0; i--) r = r * p + c[i - 1];
    return r;
}

static unsigned wkb_iv(gk_real p)
{
    if (p > GK_R(0.0)) return p <= GK_R(0.125) ? 0u : (p <= GK_R(0.5) ? 1u : 2u);
    if (p >= GK_R(-0.125)) return 3u;
    if (p >= GK_R(-0.5)) return 4u;
    if (p >= GK_R(-2.0)) return 5u;
    return p >= GK_R(-8.0) ? 6u : 7u;
}

/* Smallest order N <= WKB_NMAX whose first omitted terms are at most tol_a (amplitude) and
 * tol_p (phase from the turning point); WKB_NMAX + 1 when there is none (also for p = 0 and
 * NaN). */
static unsigned wkb_order(gk_real p, gk_real z, gk_real tol_a, gk_real tol_p)
{
    unsigned iv = wkb_iv(p), N;
    gk_real ap = GK_FABS(p), m = ap > GK_R(1.0) ? ap : GK_R(1.0);
    gk_real za = z / (ap * ap * ap) * m, zp = za * m * m;
    gk_real pa = za, pp;
    const gk_real *BA = wkb_BA + 10u * iv, *BT = wkb_BT + 10u * iv;
    if (!(za <= GK_R(1.0))) return WKB_NMAX + 1u; /* also p = 0, NaN */
    pp = GK_SQRT(zp);
    for (N = 0u; N <= WKB_NMAX; N++) {
        gk_real a = pa * BA[N];
        if (a <= tol_a && pp * BT[N] <= tol_p) return N;
        pa *= za;
        pp *= zp;
    }
    return WKB_NMAX + 1u;
}

int gki_cvg_wkb_adm(gk_real p, gk_real z)
{
    return wkb_order(p, z, WKB_TOL_E, GK_R(0.5) * WKB_TOL_P) <= WKB_NMAX ||
           wkb_order(p, z, WKB_TOL_P / GK_R(1024.0), GK_REAL_MAX) <= WKB_NMAX;
}

gk_real gki_cvg_wkb_edge(gk_real z, gk_real cz, int side, int within)
{
    /* intervals of |p|: oscillatory 0..2, exponential 3..7 (the order of wkb_iv) */
    static const gk_real lo[8] = {GK_R(0.0),   GK_R(0.125), GK_R(0.5), GK_R(0.0),
                                  GK_R(0.125), GK_R(0.5),   GK_R(2.0), GK_R(8.0)};
    static const gk_real hi[8] = {GK_R(0.125), GK_R(0.5), GK_R(1.0), GK_R(0.125),
                                  GK_R(0.5),   GK_R(2.0), GK_R(8.0), GK_REAL_MAX};
    unsigned iv = side ? 3u : 0u, i1 = side ? 8u : 3u;
    gk_real g = GK_SQRT(z), cand;
    for (; iv < i1; iv++) {
        if (lo[iv] < GK_R(1.0)) { /* m = 1 on |p| <= 1: |zeta| <= ZA, ZP */
            gk_real top = hi[iv] < GK_R(1.0) ? hi[iv] : GK_R(1.0);
            cand = GK_R(1.01) * cz * (within ? WKB_ES[iv] : WKB_EC[iv]);
            if (cand <= lo[iv]) cand = GK_R(1.01) * lo[iv]; /* inside the interval (wkb_iv) */
            if (cand <= top) return cand;
        }
        if (hi[iv] > GK_R(1.0) && (within || z <= WKB_ZP[iv])) { /* m = |p| > 1: z/p^2 <= ZA */
            cand = GK_R(1.01) * g * (within ? WKB_FS[iv] : WKB_FC[iv]);
            if (cand <= lo[iv]) cand = GK_R(1.01) * lo[iv];
            if (cand <= GK_R(1.0)) cand = GK_R(1.01);
            if (cand <= hi[iv]) return cand;
        }
    }
    return GK_R(-1.0);
}

/* o[0] = 1 + sum zeta^n P_n(p), o[1] = sum zeta^n D_n(p), o[2] = sum zeta^(n-1) T_n(p);
 * far != 0: T_n without its leading coefficient t_n (of p^(3n-2)), and o[3] = sum z^n t_n */
CVG_NOINLINE static void wkb_sums(gk_real p, gk_real z, unsigned N, int far, gk_real o[4])
{
    gk_real zeta = z / (p * p * p), f = GK_R(0.0), g = GK_R(0.0), T = GK_R(0.0), L = GK_R(0.0);
    unsigned n, far1 = far ? 1u : 0u;
    for (n = N; n >= 1u; n--) {
        unsigned nt = (unsigned)(wkb_T_off[n] - wkb_T_off[n - 1]);
        f = zeta *
            (f + poly(wkb_P + wkb_P_off[n - 1], (unsigned)(wkb_P_off[n] - wkb_P_off[n - 1]), p));
        g = zeta *
            (g + poly(wkb_D + wkb_P_off[n - 1], (unsigned)(wkb_P_off[n] - wkb_P_off[n - 1]), p));
        T = zeta * T + poly(wkb_T + wkb_T_off[n - 1], nt - far1, p);
        L = z * (L + wkb_T[wkb_T_off[n] - 1u]);
    }
    o[0] = f + GK_R(1.0);
    o[1] = g;
    o[2] = T;
    o[3] = L;
}

/* {A, dA/dtau, F} at one end: p (signed), sp = sqrt|p|, r, g > 0, order N.
 * A = wt^(-1/2), dA/dtau = -1/2 A^3 dwt/dtau with dwt/dtau = (dwt/dp)(-2 r g), F = the phase
 * correction (tau units): finite part 0 at the turning point (far = 0), or (far != 0, an
 * exponential end of a piece within one region) 0 at |r| = infinity: there the t_n terms tend
 * to the constants -sign(r) g^(2n-1) t_n, which would cancel between the two ends (g >~ 1), and
 * are taken out in closed form: r sp/p + sign(r) = -sign(r)/(sp (|r| + sp)).
 * External linkage so that its series sums do not share a frame with the libm calls of the
 * callers. */
void gki_cvg_wkb_end(gk_real p, gk_real sp, gk_real r, gk_real g, unsigned N, int far, gk_real o[4])
{
    gk_real A, Ad, F;
    wkb_sums(p, g * g, N, far, o);
    A = GK_R(1.0) / GK_SQRT(sp * o[0]);
    Ad = GK_R(0.5) * A * A * A * (r * g * (sp / p)) * (o[0] + GK_R(2.0) * o[1]);
    F = N > 0u ? r * sp * (g / (p * p)) * o[2] : GK_R(0.0);
    if (far && N > 0u)
        F -= (r < GK_R(0.0) ? GK_R(-1.0) : GK_R(1.0)) * (o[3] / g) / (sp * (GK_FABS(r) + sp));
    o[0] = A;
    o[1] = Ad;
    o[2] = F;
}

/* x - sin x (sg = -1, f = sin x given) and sinh x - x (sg = +1, f = sinh x given) without
 * cancellation: x^3/6 (1 + sg x^2/20 (1 + sg x^2/42 (...))) below |x| = 1.5 */
static gk_real x_minus_f(gk_real x, gk_real f, gk_real sg)
{
    gk_real x2 = x * x, sx2 = sg * x2, r;
    int k;
    if (GK_FABS(x) >= GK_R(1.5)) return sg * (f - x);
    r = GK_R(1.0);
    for (k = 23; k >= 5; k -= 2) r = GK_R(1.0) + sx2 / ((gk_real)(k - 1) * (gk_real)k) * r;
    return x * x2 / GK_R(6.0) * r;
}
#define x_minus_sin(x, sinx) x_minus_f((x), (sinx), GK_R(-1.0))
#define sh_minus_x(x, shx) x_minus_f((x), (shx), GK_R(1.0))

/* integral of sqrt|p| dr from the turning point (|r| = 1) to |r| = ar, s = sqrt|p|:
 * oscillatory side (2x - sin 2x)/4, x = atan2(s, ar); exponential (sinh 2y - 2y)/4, y = asinh s
 * (sin 2x = 2 s ar, sinh 2y = 2 s ar exactly); y = x or y from LEAD_TP_Y */
static gk_real lead_tp(int osc, gk_real ar, gk_real s, gk_real y)
{
    if (osc) return GK_R(0.25) * x_minus_sin(GK_R(2.0) * y, GK_R(2.0) * s * ar);
    return GK_R(0.25) * sh_minus_x(GK_R(2.0) * y, GK_R(2.0) * s * ar);
}

/* the libm part of lead_tp (called from the piece: no libm frame under a helper's):
 * x = atan2(s, ar) (oscillatory), y = asinh s = log1p(s + s^2/(1 + ar)) (exponential) */
#define LEAD_TP_Y(osc, ar, s)                                                                      \
    ((osc) ? GK_ATAN2((s), (ar)) : GK_LOG1P((s) + (s) * (s) / (GK_R(1.0) + (ar))))

/* Oscillatory region: x = asin r1 - asin r0 = atan2(*nn, *dd) from sums of positive terms
 * (the caller calls atan2: no libm frame under gki_cvg_wkb_lead's) */
void gki_cvg_wkb_lead_x(gk_real r0, gk_real r1, gk_real s0, gk_real s1, gk_real dr, gk_real *nn,
                        gk_real *dd)
{
    *nn = GK_R(0.5) * dr * ((s0 + s1) + (r0 + r1) * (r0 + r1) / (s0 + s1));
    *dd = s0 * s1 + r0 * r1;
}

/* Exponential region: the log1p argument of d = asinh(sinh d) for gki_cvg_wkb_lead (the caller
 * calls log1p: no libm frame under gki_cvg_wkb_lead's) */
gk_real gki_cvg_wkb_lead_d(gk_real r0, gk_real r1, gk_real s0, gk_real s1, gk_real dr)
{
    gk_real a = GK_FABS(r0), b = GK_FABS(r1), sa = s0, sb = s1, den, shd;
    if (a > b) {
        a = GK_FABS(r1);
        b = GK_FABS(r0);
        sa = s1;
        sb = s0;
    }
    den = sb * a + b * sa;
    shd = den > GK_R(0.0) ? dr * (a + b) / den : GK_R(0.0);
    return shd + shd * shd / (GK_R(1.0) + GK_SQRT(GK_R(1.0) + shd * shd));
}

/* tau-phase of one region between r0 < r1 (g > 0), leading term: H * int sqrt|p| dr / dr;
 * x: oscillatory atan2 of gki_cvg_wkb_lead_x, exponential log1p of gki_cvg_wkb_lead_d (unused
 * when dr = 0) */
gk_real gki_cvg_wkb_lead(int osc, gk_real r0, gk_real r1, gk_real p0, gk_real p1, gk_real s0,
                         gk_real s1, gk_real dr, gk_real H, gk_real x)
{
    gk_real B;
    if (dr == GK_R(0.0)) return H * GK_R(0.5) * (s0 + s1);
    if (osc) {
        /* B = 2 int sqrt(p) dr */
        gk_real Nn = GK_R(0.5) * dr * ((s0 + s1) + (r0 + r1) * (r0 + r1) / (s0 + s1));
        B = x_minus_sin(x, Nn) + (GK_R(0.5) * (p0 + p1 + dr * dr) + s0 * s1) * Nn;
    } else {
        /* a = min|r| <= b = max|r| (same side): 2 int_a^b sqrt(u^2-1) du =
         * (cosh(ya+yb) - 1) sinh d + (sinh d - d), d = yb - ya (u = cosh y) */
        gk_real a = GK_FABS(r0), b = GK_FABS(r1), pa = p0, pb = p1, sa = s0, sb = s1, den, shd, d;
        if (a > b) {
            a = GK_FABS(r1);
            b = GK_FABS(r0);
            pa = p1;
            pb = p0;
            sa = s1;
            sb = s0;
        }
        den = sb * a + b * sa;
        shd = den > GK_R(0.0) ? dr * (a + b) / den : GK_R(0.0);
        d = x; /* asinh(shd), from the caller (gki_cvg_wkb_lead_d) */
        B = (b * (-pa / (GK_R(1.0) + a)) + (-pb / (GK_R(1.0) + b)) + sa * sb) * shd +
            sh_minus_x(d, shd);
    }
    return H * B / (GK_R(2.0) * dr);
}

/* (1/g) int_ra^rb |p|^(1/2) (f - 1) dr for |ra|, |rb| >= 3 on one side, order N: 8-point
 * Gauss-Legendre in v = 1/r (the integrand is smooth in v; its nearest singularities, v = +-1,
 * are far from [1/|r|] <= 1/3, so the rule's error is below 1e-16 of the integral) */
gk_real gki_cvg_wkb_quad(gk_real ra, gk_real rb, gk_real g, unsigned N)
{
    gk_real va = GK_R(1.0) / ra, vb = GK_R(1.0) / rb, mid = GK_R(0.5) * (va + vb);
    gk_real half = GK_R(0.5) * (vb - va), sum = GK_R(0.0), z = g * g;
    unsigned k, side, n;
    for (k = 0u; k < 4u; k++) {
        for (side = 0u; side < 2u; side++) {
            gk_real v = side ? mid - half * wkb_gl_x[k] : mid + half * wkb_gl_x[k];
            gk_real p = GK_R(1.0) - GK_R(1.0) / (v * v), sq = GK_SQRT(-p), zeta, f = GK_R(0.0);
            zeta = z / (p * p * p);
            for (n = N; n >= 1u; n--)
                f = zeta * (f + poly(wkb_P + wkb_P_off[n - 1],
                                     (unsigned)(wkb_P_off[n] - wkb_P_off[n - 1]), p));
            sum += wkb_gl_w[k] * sq * f / (v * v);
        }
    }
    return -sum * half / g; /* dr = -dv/v^2 */
}

/* tp-normalised basis {y_A, y_B, y_A', y_B'} (tau units) at one end: osc with Theta = ph, or exp
 * with Xi = ph; sg = +1 after the turning point, -1 before (d ph/dtau = sg wt). */
CVG_NOINLINE static void wkb_basis(int osc, gk_real A, gk_real Ad, gk_real sn, gk_real cs,
                                   gk_real sg, gk_real Y[4])
{
    if (osc) {
        Y[0] = A * cs;
        Y[1] = -A * sn;
        Y[2] = Ad * cs - sg * sn / A;
        Y[3] = -Ad * sn - sg * cs / A;
    } else {
        gk_real e = sn, ei = GK_R(1.0) / e;
        Y[0] = GK_R(0.5) * A * ei;
        Y[1] = A * e;
        Y[2] = GK_R(0.5) * (Ad - sg / A) * ei;
        Y[3] = (Ad + sg / A) * e;
    }
}

/* the transcendental part of wkb_basis (called from the piece: no libm frame under the basis'):
 * oscillatory sin and cos of ph - pi/4, exponential e^ph (in *sn) */
static void basis_fn(int osc, gk_real ph, gk_real *sn, gk_real *cs)
{
    if (osc)
        gki_cvg_sincos(ph - WKB_PIO4, sn, cs);
    else
        *sn = GK_EXP(ph);
}

gk_status gki_cvg_wkb_piece(const cvg_par *par, gk_real h, gk_real wa, gk_real wal, gk_real wb,
                            gk_real wbl, gk_real c, gk_real phi[4])
{
    gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
    gk_real H, g, z, pa, pb, ra, rb, sa, sb, dr, ph, big = GK_LOG(CVG_BIG);
    gk_real *oa = phi, ob[4]; /* the start's end data in phi (read out before phi is written) */
    unsigned Na, Nb;
    int rga, rgb;
    if (!(par->kappa > GK_R(0.0)) || !(h > GK_R(0.0)) || c == GK_R(0.0)) return GK_E_RANGE;
    H = om * h;
    g = sk * (GK_FABS(c) / om) / om;
    z = g * g;
    pa = gki_cvg_q2(par, wa, wal) / par->o2h;
    pb = gki_cvg_q2(par, wb, wbl) / par->o2h;
    ra = sg * sk * (wa / om);
    rb = sg * sk * (wb / om);
    dr = sg * sk * (((wb - wa) + (wbl - wal)) / om);
    if (!(pa != GK_R(0.0)) || !(pb != GK_R(0.0)) || !(dr >= GK_R(0.0))) return GK_E_RANGE;
    sa = GK_SQRT(GK_FABS(pa));
    sb = GK_SQRT(GK_FABS(pb));
    /* region along increasing r: 0 exponential (r < -1), 1 oscillatory, 2 exponential (r > 1) */
    rga = pa > GK_R(0.0) ? 1 : (ra < GK_R(0.0) ? 0 : 2);
    rgb = pb > GK_R(0.0) ? 1 : (rb < GK_R(0.0) ? 0 : 2);
    if (rgb < rga) return GK_E_RANGE;
    if (rga == rgb) {
        int osc = rga == 1;
        Na = wkb_order(pa, z, WKB_TOL_E, GK_R(0.5) * WKB_TOL_P);
        Nb = wkb_order(pb, z, WKB_TOL_E, GK_R(0.5) * WKB_TOL_P);
        /* cheap rejection before the closed-form phase: not even the loosest amplitude test */
        if ((Na > WKB_NMAX && wkb_order(pa, z, WKB_TOL_E, GK_REAL_MAX) > WKB_NMAX) ||
            (Nb > WKB_NMAX && wkb_order(pb, z, WKB_TOL_E, GK_REAL_MAX) > WKB_NMAX))
            return GK_E_RANGE;
        {
            gk_real x = GK_R(0.0);
            if (osc && dr != GK_R(0.0)) {
                gk_real nn, dd;
                gki_cvg_wkb_lead_x(ra, rb, sa, sb, dr, &nn, &dd);
                x = GK_ATAN2(nn, dd);
            } else if (dr != GK_R(0.0)) {
                x = GK_LOG1P(gki_cvg_wkb_lead_d(ra, rb, sa, sb, dr));
            }
            ph = gki_cvg_wkb_lead(osc, ra, rb, pa, pb, sa, sb, dr, H, x);
        }
        if (osc && !(ph <= WKB_HTMAX)) return GK_E_RANGE;
        if (!osc && !(ph <= big)) return GK_E_OVERFLOW; /* exact solution ~ e^ph */
        if (Na > WKB_NMAX || Nb > WKB_NMAX) {
            /* phase tail bounded by (1 + phase) times the amplitude terms instead */
            gk_real ta = WKB_TOL_P / (GK_R(1.0) + ph);
            if (ta > WKB_TOL_E) ta = WKB_TOL_E;
            Na = wkb_order(pa, z, ta, GK_REAL_MAX);
            Nb = wkb_order(pb, z, ta, GK_REAL_MAX);
            if (Na > WKB_NMAX || Nb > WKB_NMAX) return GK_E_RANGE;
        }
        {
            /* exponential: the T_n form cancels to about eps sum g^(2n-1) TS_n (steep ramps);
             * beyond the tolerance the correction is integrated by quadrature instead */
            unsigned Nm = Na > Nb ? Na : Nb, n, quad = 0u;
            if (!osc) {
                gk_real est = GK_R(0.0), gp = g;
                for (n = 1u; n <= Nm; n++) {
                    est += gp * wkb_TS[n - 1];
                    gp *= z;
                }
                if (GK_R(4.0) * WKB_EPS * est > WKB_TOL_P) {
                    if (!(GK_FABS(ra) >= GK_R(3.0)) || !(GK_FABS(rb) >= GK_R(3.0)))
                        return GK_E_RANGE;
                    quad = 1u;
                }
            }
            gki_cvg_wkb_end(pa, sa, ra, g, Na, !osc, oa);
            gki_cvg_wkb_end(pb, sb, rb, g, Nb, !osc, ob);
            ph += quad ? gki_cvg_wkb_quad(ra, rb, g, Nm) : ob[2] - oa[2];
        }
        if (!osc && !(ph <= big)) return GK_E_OVERFLOW;
        {
            gk_real A0 = oa[0], A1 = ob[0], A0d = oa[1], A1d = ob[1], cs, sn;
            if (osc) {
                gki_cvg_sincos(ph, &sn, &cs);
            } else {
                gk_real em = GK_EXPM1(ph), e = em + GK_R(1.0);
                cs = GK_R(0.5) * (e + GK_R(1.0) / e);
                sn = GK_R(0.5) * (em + em / e);
            }
            phi[0] = A1 / A0 * cs - A1 * A0d * sn;
            phi[1] = A1 * A0 * sn;
            phi[2] = -A1d * A0d * sn + (A1d / A0 - A0d / A1) * cs + (osc ? -sn : sn) / (A1 * A0);
            phi[3] = A1d * A0 * sn + A0 / A1 * cs;
        }
    } else {
        /* across one or both turning points: phases from the turning points */
        gk_real Xa, Xb, Wa, s = H / dr; /* 1/g = H/dr */
        int oa_ = rga == 1, ob_ = rgb == 1;
        Na = wkb_order(pa, z, WKB_TOL_E, GK_R(0.5) * WKB_TOL_P);
        Nb = wkb_order(pb, z, WKB_TOL_E, GK_R(0.5) * WKB_TOL_P);
        if (Na > WKB_NMAX || Nb > WKB_NMAX) return GK_E_RANGE;
        gki_cvg_wkb_end(pa, sa, ra, g, Na, 0, oa);
        gki_cvg_wkb_end(pb, sb, rb, g, Nb, 0, ob);
        /* start before its turning point, end after its turning point; an oscillatory end
         * beyond r = 0 from its turning point: int = pi/2 - (the integral to the other one) */
        Xa = lead_tp(oa_, GK_FABS(ra), sa, LEAD_TP_Y(oa_, GK_FABS(ra), sa));
        Xb = lead_tp(ob_, GK_FABS(rb), sb, LEAD_TP_Y(ob_, GK_FABS(rb), sb));
        if (oa_ && ra < GK_R(0.0)) Xa = WKB_PIO2 - Xa;
        if (ob_ && rb > GK_R(0.0)) Xb = WKB_PIO2 - Xb;
        Xa = s * Xa - oa[2];
        Xb = s * Xb + ob[2];
        if (!(Xa + Xb <= WKB_HTMAX)) return GK_E_RANGE; /* NaN */
        if ((oa_ ? GK_R(0.0) : Xa) + (ob_ ? GK_R(0.0) : Xb) > big) return GK_E_OVERFLOW;
        {
            gk_real sn = GK_R(0.0), cs = GK_R(0.0);
            basis_fn(oa_, Xa, &sn, &cs);
            wkb_basis(oa_, oa[0], oa[1], sn, cs, GK_R(-1.0), oa); /* in place: Ya = oa, Yb = ob */
            basis_fn(ob_, Xb, &sn, &cs);
            wkb_basis(ob_, ob[0], ob[1], sn, cs, GK_R(1.0), ob);
        }
        if (rgb - rga == 2) {
            /* the two tp-normalised oscillatory bases: [y+] = [y-] C, C = [[cb, -sb], [-sb, -cb]] */
            gk_real cb, sbt, t0, t1;
            gki_cvg_sincos(s * WKB_PIO2 - WKB_PIO2, &sbt, &cb);
            t0 = ob[0] * cb - ob[1] * sbt;
            t1 = -ob[0] * sbt - ob[1] * cb;
            ob[0] = t0;
            ob[1] = t1;
            t0 = ob[2] * cb - ob[3] * sbt;
            t1 = -ob[2] * sbt - ob[3] * cb;
            ob[2] = t0;
            ob[3] = t1;
        }
        /* Phi = Yb adj(Ya) / W(Ya), W = 1 (oscillatory start before the tp), -1 (exponential) */
        Wa = oa_ ? GK_R(1.0) : GK_R(-1.0);
        {
            gk_real y0 = oa[0], y1 = oa[1], y2 = oa[2], y3 = oa[3]; /* oa is phi */
            phi[0] = Wa * (ob[0] * y3 - ob[1] * y2);
            phi[1] = Wa * (ob[1] * y0 - ob[0] * y1);
            phi[2] = Wa * (ob[2] * y3 - ob[3] * y2);
            phi[3] = Wa * (ob[3] * y0 - ob[2] * y1);
        }
    }
    phi[1] /= om;
    phi[2] *= om;
    if (!gki_cvg_phi_ok(phi)) return GK_E_RANGE; /* caller falls back (phi overwritten) */
    return GK_OK;
}

#else
typedef int cvg_wkb_double_only; /* ISO C: no empty translation unit */
#endif
