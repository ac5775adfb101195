"""Reference model of a MEMS tuning-fork gyroscope (TFG) with imbalance, vibration and
nonlinear parallel-plate sensing, and the reference sense demodulator.

Written from Fang, Dong, Zhao, Yan, Teh, Wang, "Vibration-Induced Errors in MEMS Tuning Fork
Gyroscopes with Imbalance", Sensors 18 (2018) 1755 (equation numbers below refer to it).
The derivations, corrected formulas and the measured tables are in tools/docs/tfg.md; the
paper's printed tables are data in :mod:`gyrosim.tfg.paper`.

Public API (stable; the C demodulator of include/gyrokit/tfg.h is compared against it):

* :func:`reference_demod` - mixing + Butterworth low-pass + decimation.
* :func:`diff_capacitance` / :func:`linearize_capacitance` - eqs. A1-A2 and their exact inverse.
* :class:`TFGParams`, :func:`simulate`, :func:`calibrate`, :func:`read_rate` - the plant.
* closed forms of section 4 (``omega_*``, ``rho_*``, ``eta_*``).

Units: SI throughout (m, kg, N, s, F), angles in rad unless a name says ``_deg``/``_dps``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
import scipy.linalg
import scipy.signal

__all__ = [
    "G0", "EPS0", "DEMOD_ORDER_MIN", "DEMOD_ORDER_MAX", "demod_check", "demod_sos",
    "reference_phase", "reference_demod", "demod_output_times", "diff_capacitance",
    "linearize_capacitance", "TFG_TYPES", "AXES", "Vibration", "TFGParams", "StateSpace",
    "SimResult", "simulate", "forcing_samples", "foh_matrices", "simulate_foh",
    "fourier_phasor", "Calibration", "calibrate", "Reading", "read_rate", "omega_coupled",
    "omega_uncoupled", "omega_stiffness", "mode_factors_stiffness", "omega_mass",
    "mode_factors_mass", "rho_k_coupled_novib", "rho_k_coupled_vib", "J_k", "phi_k",
    "rho_uncoupled_complex", "rho_k_uncoupled", "rho_m_coupled_drive", "rho_m_coupled_coriolis",
    "rho_m_coupled_vib", "rho_m_uncoupled", "rho_c_uncoupled", "eta_paper", "eta_corrected",
    "ideal_sensitivity", "analytic_calibration", "eta_exact",
]

G0 = 9.80665          # m/s^2 per g
EPS0 = 8.8541878128e-12  # F/m

# ---------------------------------------------------------------------------------------------
# Reference demodulator
# ---------------------------------------------------------------------------------------------

DEMOD_ORDER_MIN = 1
DEMOD_ORDER_MAX = 8


def demod_check(fs: float, f0: float, cutoff_hz: float, order: int, decim: int) -> None:
    """Raise ValueError unless (fs, f0, cutoff_hz, order, decim) is a valid demodulator setup.

    Rules: all values finite; fs > 0; 0 < f0 < fs/2 (internal reference below Nyquist);
    integer order in [1, 8]; integer decim >= 1; 0 < cutoff_hz < fs/(2*decim) (the low-pass
    corner must lie below the output Nyquist frequency).
    """
    for name, val in (("fs", fs), ("f0", f0), ("cutoff_hz", cutoff_hz)):
        if not np.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if fs <= 0:
        raise ValueError(f"fs must be > 0, got {fs}")
    if not 0 < f0 < fs / 2:
        raise ValueError(f"f0 must satisfy 0 < f0 < fs/2 = {fs / 2}, got {f0}")
    if int(order) != order or not DEMOD_ORDER_MIN <= order <= DEMOD_ORDER_MAX:
        raise ValueError(f"order must be an integer in [{DEMOD_ORDER_MIN}, {DEMOD_ORDER_MAX}], got {order}")
    if int(decim) != decim or decim < 1:
        raise ValueError(f"decim must be an integer >= 1, got {decim}")
    if not 0 < cutoff_hz < fs / (2 * decim):
        raise ValueError(f"cutoff_hz must satisfy 0 < cutoff < fs/(2*decim) = {fs / (2 * decim)}, got {cutoff_hz}")


def demod_sos(fs: float, cutoff_hz: float = 100.0, order: int = 4) -> np.ndarray:
    """Second-order sections of the demodulator low-pass: ``scipy.signal.butter(order, cutoff_hz,
    btype='low', fs=fs, output='sos')`` (digital Butterworth by the bilinear transform with the
    corner pre-warped, so |H| = 1/sqrt(2) exactly at cutoff_hz and |H(0)| = 1)."""
    return scipy.signal.butter(int(order), cutoff_hz, btype="low", fs=fs, output="sos")


def reference_phase(n: np.ndarray, fs: float, f0: float, phase_rad: float) -> np.ndarray:
    """Reference phase theta[n] = 2*pi*f0*n/fs + phase_rad (n = 0, 1, ... is the input sample
    index, so sample n is taken at t = n/fs). Computed as 2*pi*frac(f0*n/fs) + phase_rad to keep
    full double precision for long records."""
    cyc = np.mod(np.asarray(n, dtype=np.float64) * (f0 / fs), 1.0)
    return 2.0 * np.pi * cyc + phase_rad


def reference_demod(samples: ArrayLike, fs: float, f0: float, phase_rad: float = 0.0,
                    cutoff_hz: float = 100.0, order: int = 4, decim: int = 1, scale: float = 1.0,
                    reference: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Reference synchronous demodulator of the sense signal. Returns ``(rate, quad)``.

    Exact definition (the C demodulator matches it sample for sample up to rounding):

    1. Input sample x[n] is taken at t_n = n/fs, n = 0 .. N-1.
    2. Reference: internal NCO with theta[n] = 2*pi*f0*n/fs + phase_rad, r_i[n] = cos(theta[n]),
       r_q[n] = sin(theta[n]).  External mode (``reference`` given): ``reference`` is an array of
       shape (N,) giving r_i[n] (then r_q is not available and ``quad`` is all NaN) or of shape
       (N, 2) giving columns (r_i[n], r_q[n]); f0 and phase_rad then only enter the validity
       check. External references are used as supplied (unit amplitude expected; any other
       amplitude multiplies the outputs).
    3. Mixing: p[n] = 2*x[n]*r_i[n], q[n] = 2*x[n]*r_q[n].
    4. Low-pass: both through the same ``order``-th order digital Butterworth low-pass with corner
       ``cutoff_hz`` (see :func:`demod_sos`), applied with ``scipy.signal.sosfilt`` from zero
       initial state (the filter starts at rest at n = 0).
    5. Decimation: keep samples n = decim-1, 2*decim-1, ... (output k is the filter output at
       input index n_k = (k+1)*decim - 1, i.e. at t = n_k/fs; with decim = 1 every sample).
    6. Scaling: rate = scale * LP(p)[n_k], quad = scale * LP(q)[n_k].

    Hence an input x[n] = A*cos(theta[n]) + B*sin(theta[n]) settles to rate = scale*A and
    quad = scale*B (the 2*f0 mixing images are attenuated by the low-pass).

    Parameters: samples (N,) real; fs sample rate (Hz); f0 reference frequency (Hz); phase_rad
    reference phase (rad); cutoff_hz low-pass -3 dB corner (Hz); order Butterworth order
    (integer 1..8); decim decimation factor (integer >= 1); scale output scale factor.
    Raises ValueError on an invalid setup (see :func:`demod_check`) or non-finite samples.
    Output length is floor(N/decim).
    """
    demod_check(fs, f0, cutoff_hz, order, decim)
    if not np.isfinite(phase_rad) or not np.isfinite(scale):
        raise ValueError("phase_rad and scale must be finite")
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError("samples must be one-dimensional")
    if not np.all(np.isfinite(x)):
        raise ValueError("samples must be finite")
    n = np.arange(x.size)
    if reference is None:
        th = reference_phase(n, fs, f0, phase_rad)
        ri, rq = np.cos(th), np.sin(th)
    else:
        r = np.asarray(reference, dtype=np.float64)
        if r.shape == (x.size,):
            ri, rq = r, None
        elif r.shape == (x.size, 2):
            ri, rq = r[:, 0], r[:, 1]
        else:
            raise ValueError(f"reference must have shape ({x.size},) or ({x.size}, 2), got {r.shape}")
        if not np.all(np.isfinite(r)):
            raise ValueError("reference must be finite")
    sos = demod_sos(fs, cutoff_hz, order)
    rate = scipy.signal.sosfilt(sos, 2.0 * x * ri)[decim - 1::decim] * scale
    if rq is None:
        quad = np.full_like(rate, np.nan)
    else:
        quad = scipy.signal.sosfilt(sos, 2.0 * x * rq)[decim - 1::decim] * scale
    return rate, quad


def demod_output_times(n_samples: int, fs: float, decim: int = 1) -> np.ndarray:
    """Times (s) of the outputs of :func:`reference_demod`: t_k = ((k+1)*decim - 1)/fs."""
    k = np.arange(n_samples // decim)
    return ((k + 1) * decim - 1) / fs


# ---------------------------------------------------------------------------------------------
# Differential parallel-plate sense capacitance (Appendix A) and its exact inverse
# ---------------------------------------------------------------------------------------------

def diff_capacitance(v: ArrayLike, eps_as: float, d1: float, d2: float) -> np.ndarray:
    """Differential readout of one gyro, eqs. (A1)/(A2):
    dC = C1 - C2 = 4*eps_as*v*(1/(d1^2 - v^2) - 1/(d2^2 - v^2)).

    v sense displacement (m, |v| < d1), eps_as permittivity times overlap area of one capacitor
    group (F*m; multiply by the number of plates per group), d1 < d2 the two initial gaps (m).
    """
    v = np.asarray(v, dtype=np.float64)
    v2 = v * v
    return 4.0 * eps_as * v * (1.0 / (d1 * d1 - v2) - 1.0 / (d2 * d2 - v2))


def linearize_capacitance(dC: ArrayLike, eps_as: float, d1: float, d2: float, tol: float = 1e-15,
                          max_iter: int = 60) -> np.ndarray:
    """Exact inverse of :func:`diff_capacitance`: the displacement v (m) with |v| < d1 that
    produces the differential readout dC (F).

    Writing y = dC / (4*eps_as*(d2^2 - d1^2)), eq. (A1) is y = g(v) = v / ((d1^2-v^2)(d2^2-v^2)),
    odd and strictly increasing on (-d1, d1) (numerator increasing, denominator positive and
    decreasing in |v|), so the inverse is unique. It is found by Newton's method on g, safeguarded
    by bisection inside the bracket [0, d1) applied to |y| (vectorised over dC).
    Raises ValueError for d1 <= 0, d2 <= d1, eps_as <= 0 or non-finite dC.
    """
    if not (d1 > 0 and d2 > d1 and eps_as > 0):
        raise ValueError("need 0 < d1 < d2 and eps_as > 0")
    dC = np.asarray(dC, dtype=np.float64)
    if not np.all(np.isfinite(dC)):
        raise ValueError("dC must be finite")
    a, c = d1 * d1, d2 * d2
    y = dC / (4.0 * eps_as * (c - a))
    s = np.sign(y)
    ya = np.abs(y)
    lo = np.zeros_like(ya)
    hi = np.full_like(ya, d1)
    v = np.minimum(ya * a * c, 0.5 * d1)  # linear estimate, kept inside the bracket
    for _ in range(max_iter):
        v2 = v * v
        den = (a - v2) * (c - v2)
        f = v / den - ya
        # d/dv [v/((a-v^2)(c-v^2))] = (a*c + v^2*(... )) / den^2 ; written out:
        dg = (den + 2.0 * v2 * ((c - v2) + (a - v2))) / (den * den)
        lo = np.where(f < 0, v, lo)
        hi = np.where(f > 0, v, hi)
        vn = v - f / dg
        bad = ~((vn > lo) & (vn < hi))
        vn = np.where(bad, 0.5 * (lo + hi), vn)
        done = np.abs(vn - v) <= tol * np.maximum(np.abs(vn), 1e-300) + 1e-30 * d1
        v = vn
        if np.all(done):
            break
    return s * v


# ---------------------------------------------------------------------------------------------
# Plant: two gyros, each with a drive and a sense degree of freedom (DD type)
# ---------------------------------------------------------------------------------------------

TFG_TYPES = ("UU", "UC", "CU", "CC")
AXES = ("drive", "sense")


@dataclasses.dataclass
class Vibration:
    """In-phase external acceleration a_v(t) = amp * sin(2*pi*freq*t + phase) of the device along
    ``axis`` ('drive' or 'sense'), active for t_on <= t < t_off (amp in m/s^2, freq in Hz,
    phase in rad, times in s)."""
    axis: str
    amp: float
    freq: float
    phase: float = 0.0
    t_on: float = 0.0
    t_off: float = math.inf

    def __post_init__(self):
        if self.axis not in AXES:
            raise ValueError(f"vibration axis must be one of {AXES}, got {self.axis!r}")
        if not (np.isfinite(self.amp) and np.isfinite(self.freq) and self.freq > 0
                and np.isfinite(self.phase) and self.t_off > self.t_on):
            raise ValueError("vibration needs finite amp, freq > 0, finite phase, t_off > t_on")


@dataclasses.dataclass
class TFGParams:
    """Parameters of the two-gyro TFG (defaults: Table 2 of the paper, b = 0.5 as in Fig. 6).

    Coupling type ``tfg_type``: first letter drive axis, second sense axis; 'C' coupled by a
    spring k_c = b*k between the left and right gyro on that axis, 'U' uncoupled.
    Stiffness rule ``stiffness``:
      * 'tuned' (default): on each axis k = m*w0^2/(1+2b) when coupled and k = m*w0^2 when
        uncoupled, so the ideal anti-phase mode of every axis of every type is at f0
        (w0 = 2*pi*f0). This is what the paper states it keeps ("operating and ideal anti-phase
        resonant frequency at 10 kHz", Table 5). Table 2's 3.95 N/m is exactly this rule for the
        drive axis with b = 0.5 (2 ug * w0^2 / 2) and its 2.26 N/m for the sense axis with b = 0.2
        (0.8 ug * w0^2 / 1.4).
      * 'table2': k_d = 3.95 N/m, k_s = 2.26 N/m for every type as printed (tested assumption).
    Imbalance of the right gyro (left one is nominal): ak_*, am_*, ac_* multiply the right gyro's
    stiffness, mass and damping on the drive (_d) or sense (_s) axis. The coupling spring keeps
    k_c = b*k of the nominal gyro. Mass imbalance of the sense axis also scales the Coriolis
    and the inertial vibration force of the right sense mass; of the drive axis only the drive
    DOF.
    Drive: open-loop forces F_L = +F_d sin(w0 t), F_R = -F_d sin(w0 t) on the drive DOFs.
    Rotation rate ``rate_dps`` (deg/s) about the normal axis: Coriolis force -2*m_s*Omega*x_dot
    on each sense DOF (from its own drive velocity) and, if ``coriolis_backaction``, the reaction
    +2*m_s*Omega*y_dot on the drive DOF.
    Sense capacitance: per gyro C0 = 4*eps_as*(1/d1 + 1/d2) (eq. 8); eps_as is derived from C0.
    """
    tfg_type: str = "CC"
    f0: float = 10e3
    m_d: float = 2e-9
    m_s: float = 0.8e-9
    c_d: float = 2.5e-6
    c_s: float = 1.0e-6
    F_d: float = 0.2e-6
    b_d: float = 0.5
    b_s: float = 0.5
    stiffness: str = "tuned"
    k_d_table: float = 3.95
    k_s_table: float = 2.26
    ak_d: float = 1.0
    am_d: float = 1.0
    ac_d: float = 1.0
    ak_s: float = 1.0
    am_s: float = 1.0
    ac_s: float = 1.0
    rate_dps: float = 100.0
    d1: float = 1e-6
    d2: float = 2e-6
    C0: float = 5.31e-13
    coriolis_backaction: bool = True
    f_drive: float | None = None   # drive-force frequency (Hz); None = f0 (the paper's operation)
    retune: bool = False           # tested assumption: rescale K of an imbalanced coupled axis so its w2 = w0

    def __post_init__(self):
        if self.tfg_type not in TFG_TYPES:
            raise ValueError(f"tfg_type must be one of {TFG_TYPES}, got {self.tfg_type!r}")
        if self.stiffness not in ("tuned", "table2"):
            raise ValueError("stiffness must be 'tuned' or 'table2'")
        pos = ("f0", "m_d", "m_s", "c_d", "c_s", "F_d", "b_d", "b_s", "k_d_table", "k_s_table",
               "ak_d", "am_d", "ac_d", "ak_s", "am_s", "ac_s", "d1", "d2", "C0")
        for name in pos:
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        if not np.isfinite(self.rate_dps):
            raise ValueError("rate_dps must be finite")
        if self.d2 <= self.d1:
            raise ValueError("need d1 < d2")
        if self.f_drive is not None and not (np.isfinite(self.f_drive) and self.f_drive > 0):
            raise ValueError("f_drive must be None or finite and > 0")

    # -- derived quantities --
    @property
    def w0(self) -> float:
        return 2.0 * math.pi * self.f0

    def coupled(self, axis: str) -> bool:
        return self.tfg_type[0 if axis == "drive" else 1] == "C"

    def b(self, axis: str) -> float:
        """Effective coupling ratio of an axis (0 when uncoupled)."""
        if not self.coupled(axis):
            return 0.0
        return self.b_d if axis == "drive" else self.b_s

    def k_nominal(self, axis: str) -> float:
        """Stiffness of the nominal (left) gyro on an axis (N/m)."""
        if self.stiffness == "table2":
            return self.k_d_table if axis == "drive" else self.k_s_table
        m = self.m_d if axis == "drive" else self.m_s
        return m * self.w0 ** 2 / (1.0 + 2.0 * self.b(axis))

    @property
    def eps_as(self) -> float:
        """Permittivity * overlap area of one capacitor group (F*m) from C0 = 4*eps_as*(1/d1+1/d2)."""
        return self.C0 / (4.0 * (1.0 / self.d1 + 1.0 / self.d2))

    @property
    def omega_rad(self) -> float:
        return math.radians(self.rate_dps)

    def axis_matrices(self, axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, C, K) 2x2 of one axis, DOF order (left, right)."""
        d = axis == "drive"
        m = self.m_d if d else self.m_s
        c = self.c_d if d else self.c_s
        ak, am, ac = (self.ak_d, self.am_d, self.ac_d) if d else (self.ak_s, self.am_s, self.ac_s)
        k = self.k_nominal(axis)
        kc = self.b(axis) * k
        M = np.diag([m, am * m])
        C = np.diag([c, ac * c])
        K = np.array([[k + kc, -kc], [-kc, ak * k + kc]])
        if self.retune and self.coupled(axis):
            w2sq = np.max(scipy.linalg.eigvals(K, M).real)
            K = K * (self.w0 ** 2 / w2sq)
        return M, C, K

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, D, K) 4x4 with DOF order q = (x_L, x_R, y_L, y_R): drive then sense, left then right.
        D = damping + gyroscopic (Coriolis) matrix; M q'' + D q' + K q = f(t)."""
        Md, Cd, Kd = self.axis_matrices("drive")
        Ms, Cs, Ks = self.axis_matrices("sense")
        M = scipy.linalg.block_diag(Md, Ms)
        D = scipy.linalg.block_diag(Cd, Cs)
        K = scipy.linalg.block_diag(Kd, Ks)
        W = self.omega_rad
        for g in (0, 1):
            ms = Ms[g, g]
            D[2 + g, g] += 2.0 * ms * W          # sense: +2 m_s W x' on the LHS  (F_y = -2 m_s W x')
            if self.coriolis_backaction:
                D[g, 2 + g] -= 2.0 * ms * W      # drive: -2 m_s W y' on the LHS  (F_x = +2 m_s W y')
        return M, D, K

    def inertial_masses(self, axis: str) -> np.ndarray:
        """Masses that the vibration acceleration acts on, per DOF (4,) for a vibration on ``axis``."""
        M, _, _ = self.matrices()
        mask = np.array([1, 1, 0, 0] if axis == "drive" else [0, 0, 1, 1], dtype=float)
        return np.diag(M) * mask


class StateSpace:
    """First-order form z' = A z + B f of the plant, with the scaled state
    z = (q, q'/w0) (so that both halves have the same units and A is well conditioned)."""

    def __init__(self, p: TFGParams):
        M, D, K = p.matrices()
        self.w0 = p.w0
        Mi = np.linalg.inv(M)
        n = M.shape[0]
        w0 = p.w0
        self.A = np.block([[np.zeros((n, n)), w0 * np.eye(n)],
                           [-Mi @ K / w0, -Mi @ D]])
        self.B = np.vstack([np.zeros((n, n)), Mi / w0])
        self.lam, self.V = np.linalg.eig(self.A)
        self.Vi = np.linalg.inv(self.V)
        self.n = n

    def phasor(self, w: float, U: np.ndarray) -> np.ndarray:
        """Steady-state complex state amplitude Z for the force Re(U e^{jwt}): Z = (jwI - A)^-1 B U."""
        return np.linalg.solve(1j * w * np.eye(2 * self.n) - self.A, self.B @ U)


def _forcing_components(p: TFGParams, vibs: Sequence[Vibration]):
    """List of (w, U, t_on, t_off): force Re(U e^{jwt}) on the 4 DOFs, active on [t_on, t_off)."""
    comps = []
    # sin(wt + ph) = Re(-j e^{j ph} e^{jwt})
    Ud = np.array([p.F_d, -p.F_d, 0.0, 0.0]) * (-1j)
    wd = p.w0 if p.f_drive is None else 2.0 * math.pi * p.f_drive
    comps.append((wd, Ud, -math.inf, math.inf))
    for v in vibs:
        U = -p.inertial_masses(v.axis) * v.amp * (-1j * np.exp(1j * v.phase))
        comps.append((2.0 * math.pi * v.freq, U, v.t_on, v.t_off))
    return comps


@dataclasses.dataclass
class SimResult:
    t: np.ndarray        # sample times (s)
    q: np.ndarray        # (4, N) displacements x_L, x_R, y_L, y_R (m)
    qd: np.ndarray       # (4, N) velocities (m/s)
    dC_L: np.ndarray     # differential readout of the left gyro (F), eq. A1
    dC_R: np.ndarray     # of the right gyro (F), eq. A2
    params: TFGParams

    @property
    def C_o(self) -> np.ndarray:
        """Final differential output C_o = dC_L - dC_R (F)."""
        return self.dC_L - self.dC_R


def simulate(p: TFGParams, vibs: Sequence[Vibration] = (), fs: float = 200e3, duration: float = 0.06,
             start: str = "steady") -> SimResult:
    """Exact response of the linear plant sampled at t_n = n/fs, n = 0 .. round(duration*fs)-1.

    The forcing is a sum of sinusoids switched on/off at given times, so the solution is exact
    (to rounding) by superposition: in each interval between switching instants
    z(t) = sum_k Re(Z_k e^{j w_k t}) + V exp(L (t - t_s)) V^-1 (z(t_s) - z_p(t_s)), with
    Z_k = (j w_k I - A)^-1 B U_k the steady-state phasors and V, L the eigenvectors and
    eigenvalues of A (state continuity at every switching instant). There is no time step;
    :func:`simulate_foh` is an independent check with a first-order-hold discretisation.

    start: 'steady' - the state at t = 0 is the periodic steady state of the components active
    at t = 0 (no start-up transient); 'rest' - z(0) = 0 (device at rest, drive switched on at 0).
    """
    if start not in ("steady", "rest"):
        raise ValueError("start must be 'steady' or 'rest'")
    ss = StateSpace(p)
    N = int(round(duration * fs))
    t = np.arange(N) / fs
    comps = _forcing_components(p, vibs)
    phasors = [ss.phasor(w, U) for (w, U, _, _) in comps]
    bounds = sorted({0.0, duration} | {tt for (_, _, a, b) in comps for tt in (a, b) if 0.0 < tt < duration})

    def zp(tt, active):
        out = np.zeros((2 * ss.n, np.size(tt)), dtype=complex)
        for (w, _, _, _), Z, act in zip(comps, phasors, active):
            if act:
                out += Z[:, None] * np.exp(1j * w * np.atleast_1d(tt))[None, :]
        return out.real

    def active_at(tt):
        return [a <= tt < b for (_, _, a, b) in comps]

    z = np.zeros((2 * ss.n, N))
    act0 = active_at(0.0)
    z_start = zp(0.0, act0)[:, 0] if start == "steady" else np.zeros(2 * ss.n)
    for ts, te in zip(bounds[:-1], bounds[1:]):
        act = active_at(ts)
        c = ss.Vi @ (z_start - zp(ts, act)[:, 0])
        idx = np.nonzero((t >= ts) & (t < te))[0] if te < duration else np.nonzero(t >= ts)[0]
        if idx.size:
            tau = t[idx] - ts
            hom = (ss.V @ (np.exp(np.outer(ss.lam, tau)) * c[:, None])).real
            z[:, idx] = zp(t[idx], act) + hom
        # state at the end of the segment (continuity into the next one)
        z_start = zp(te, act)[:, 0] + (ss.V @ (np.exp(ss.lam * (te - ts)) * c)).real
    q = z[:ss.n]
    qd = z[ss.n:] * p.w0
    ea = p.eps_as
    return SimResult(t=t, q=q, qd=qd, dC_L=diff_capacitance(q[2], ea, p.d1, p.d2),
                     dC_R=diff_capacitance(q[3], ea, p.d1, p.d2), params=p)


def forcing_samples(p: TFGParams, vibs: Sequence[Vibration], t: np.ndarray) -> np.ndarray:
    """Force vector f(t) (4, len(t)) on the DOFs at times t (N)."""
    f = np.zeros((4, t.size))
    for (w, U, a, b) in _forcing_components(p, vibs):
        on = (t >= a) & (t < b)
        f += (U[:, None] * np.exp(1j * w * t)[None, :]).real * on
    return f


def foh_matrices(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First-order-hold discretisation of z' = A z + B u with step h, via one matrix exponential:
    expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]]) = [[Phi, G1, G2], ...]; then for u linear between
    samples z[k+1] = Phi z[k] + G1 u[k] + G2 (u[k+1] - u[k]) exactly."""
    n, m = B.shape
    E = np.zeros((n + 2 * m, n + 2 * m))
    E[:n, :n] = A * h
    E[:n, n:n + m] = B * h
    E[n:n + m, n + m:] = np.eye(m)
    F = scipy.linalg.expm(E)
    return F[:n, :n], F[:n, n:n + m], F[:n, n + m:]


def simulate_foh(p: TFGParams, vibs: Sequence[Vibration] = (), fs: float = 200e3, duration: float = 0.01,
                 oversample: int = 8, z0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Independent check of :func:`simulate`: first-order-hold exact discretisation of the linear
    part with the forcing sampled at fs*oversample (the only approximation is the linear
    interpolation of the forcing between internal steps, error O(h^2)). Returns (t, q) at fs.
    z0: initial scaled state (default: at rest)."""
    ss = StateSpace(p)
    h = 1.0 / (fs * oversample)
    N = int(round(duration * fs))
    Nint = (N - 1) * oversample + 1
    ti = np.arange(Nint) * h
    u = forcing_samples(p, vibs, ti)
    Phi, G1, G2 = foh_matrices(ss.A, ss.B, h)
    Gu = G1 @ u[:, :-1] + G2 @ (u[:, 1:] - u[:, :-1])   # (8, Nint-1)
    z = np.zeros(2 * ss.n) if z0 is None else np.array(z0, dtype=float)
    out = np.empty((2 * ss.n, N))
    out[:, 0] = z
    for k in range(Nint - 1):
        z = Phi @ z + Gu[:, k]
        if (k + 1) % oversample == 0:
            out[:, (k + 1) // oversample] = z
    return np.arange(N) / fs, out[:ss.n]


# ---------------------------------------------------------------------------------------------
# Calibration and rate read-out through the reference demodulator
# ---------------------------------------------------------------------------------------------

def fourier_phasor(x: np.ndarray, fs: float, f: float) -> complex:
    """Complex amplitude P of x at frequency f (x ~ Re(P e^{j 2 pi f t}), t = n/fs), from a
    least-squares fit of cos/sin over the whole record (exact for a periodic steady state over
    whole periods)."""
    t = np.arange(x.size) / fs
    c, s = np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)
    G = np.array([[c @ c, c @ s], [c @ s, s @ s]])
    a, b = np.linalg.solve(G, np.array([c @ x, s @ x]))
    return complex(a, -b)


@dataclasses.dataclass
class Calibration:
    """Demodulator setting of one TFG design: phase (rad) and scale (deg/s per F) such that the
    ideal design (no imbalance, no vibration) reads rate = rate_dps, quad = 0."""
    phase_rad: float
    scale: float
    fs: float
    linearized: bool = False
    reference: str = "nco"          # 'nco' (internal reference) or 'pickoff' (left drive pickoff)
    pickoff_offset_rad: float = 0.0  # 'pickoff': phase of the sense signal minus that of x_L


def _pickoff_reference(res: "SimResult", f0: float, fs: float, offset: float) -> np.ndarray:
    """External reference (N, 2) from the left drive pickoff: x_L and x_L'/w0, normalised to unit
    amplitude (as an amplitude control would) and rotated by ``offset``:
    r_i = cos(theta_L + offset), r_q = sin(theta_L + offset), theta_L the phase of x_L."""
    x = res.q[0]
    xq = res.qd[0] / (2.0 * math.pi * f0)          # = -X sin(theta_L) for x = X cos(theta_L)
    X = abs(fourier_phasor(x, fs, f0))
    c, s_ = math.cos(offset), math.sin(offset)
    ri = (x * c + xq * s_) / X
    rq = (x * s_ - xq * c) / X
    return np.column_stack([ri, rq])


def _sense_signal(res: SimResult, linearize: bool) -> np.ndarray:
    """Signal fed to the demodulator: C_o = dC_L - dC_R (F), or with ``linearize`` the
    per-gyro inverted readouts mapped back to the linear capacitance scale,
    A_lin * (v_L' - v_R'), A_lin = 4 eps_as (1/d1^2 - 1/d2^2), v' = linearize_capacitance(dC)."""
    p = res.params
    if not linearize:
        return res.C_o
    ea = p.eps_as
    vL = linearize_capacitance(res.dC_L, ea, p.d1, p.d2)
    vR = linearize_capacitance(res.dC_R, ea, p.d1, p.d2)
    return 4.0 * ea * (1.0 / p.d1 ** 2 - 1.0 / p.d2 ** 2) * (vL - vR)


def calibrate(p: TFGParams, fs: float = 200e3, linearize: bool = False,
              reference: str = "nco") -> Calibration:
    """Calibrate the read-out of design ``p`` on its ideal twin (all imbalance ratios 1, no
    vibration): steady-state phasor P of the sense signal at f0 over 100 whole periods;
    phase = arg P (so the signal is |P| cos(w0 t + phase)), scale = rate_dps / |P|.
    reference='pickoff' (tested alternative): the demodulator mixes with the unit-amplitude left
    drive pickoff rotated by arg P - arg X_L (see :func:`_pickoff_reference`)."""
    if reference not in ("nco", "pickoff"):
        raise ValueError("reference must be 'nco' or 'pickoff'")
    ideal = dataclasses.replace(p, ak_d=1.0, am_d=1.0, ac_d=1.0, ak_s=1.0, am_s=1.0, ac_s=1.0)
    per = 100.0 / p.f0
    res = simulate(ideal, (), fs=fs, duration=per, start="steady")
    P = fourier_phasor(_sense_signal(res, linearize), fs, p.f0)
    off = float(np.angle(P) - np.angle(fourier_phasor(res.q[0], fs, p.f0)))
    return Calibration(phase_rad=float(np.angle(P)), scale=float(p.rate_dps / abs(P)), fs=fs,
                       linearized=linearize, reference=reference, pickoff_offset_rad=off)


@dataclasses.dataclass
class Reading:
    t: np.ndarray        # output times (s)
    rate: np.ndarray     # demodulated rate (deg/s)
    quad: np.ndarray     # demodulated quadrature (deg/s)
    mean: float          # mean rate over the averaging window
    lo: float            # minimum rate over the window
    hi: float            # maximum rate over the window
    quad_mean: float

    @property
    def extreme(self) -> float:
        """Whichever of lo, hi lies farther from the ideal reading of 100 deg/s (for time-varying
        outputs: the paper marks 'the outputs farthest away from an ideal output')."""
        return self.lo if abs(self.lo - 100.0) > abs(self.hi - 100.0) else self.hi


def read_rate(p: TFGParams, vibs: Sequence[Vibration] = (), cal: Calibration | None = None,
              fs: float = 200e3, duration: float = 0.06, window: float = 0.02, decim: int = 10,
              linearize: bool = False, start: str = "steady") -> Reading:
    """Simulate ``p`` under ``vibs`` and read the rate through :func:`reference_demod` (100 Hz,
    4th order) with the calibration of the ideal twin; statistics over the last ``window`` s."""
    if cal is None:
        cal = calibrate(p, fs, linearize)
    res = simulate(p, vibs, fs=fs, duration=duration, start=start)
    x = _sense_signal(res, linearize)
    ref = None if cal.reference == "nco" else _pickoff_reference(res, p.f0, fs, cal.pickoff_offset_rad)
    rate, quad = reference_demod(x, fs, p.f0, cal.phase_rad, 100.0, 4, decim, cal.scale, reference=ref)
    t = demod_output_times(x.size, fs, decim)
    w = t >= duration - window
    return Reading(t=t, rate=rate, quad=quad, mean=float(rate[w].mean()), lo=float(rate[w].min()),
                   hi=float(rate[w].max()), quad_mean=float(quad[w].mean()))


# ---------------------------------------------------------------------------------------------
# Closed forms of section 4 (corrected where the paper has typos; see tools/docs/tfg.md)
# ---------------------------------------------------------------------------------------------

def omega_coupled(kL: float, kR: float, kc: float, mL: float, mR: float) -> tuple[float, float]:
    """Eq. (13) (with the paper's m_1, m_2 read as m_L, m_R): (w1, w2) rad/s, w1 < w2, of
    M = diag(mL, mR), K = [[kL+kc, -kc], [-kc, kR+kc]]."""
    p, q = (kL + kc) / mL, (kR + kc) / mR
    r = math.sqrt((p - q) ** 2 + 4.0 * kc * kc / (mL * mR))
    return math.sqrt(0.5 * (p + q - r)), math.sqrt(0.5 * (p + q + r))


def omega_uncoupled(kL: float, kR: float, mL: float, mR: float) -> tuple[float, float]:
    """Eq. (14): (w_L, w_R) = (sqrt(kL/mL), sqrt(kR/mR)) rad/s."""
    return math.sqrt(kL / mL), math.sqrt(kR / mR)


def omega_stiffness(a_k: float, b: float, k: float, m: float) -> tuple[float, float]:
    """Eq. (15): coupled gyros with right stiffness a_k*k, coupling b*k, equal masses m."""
    r = math.sqrt((1.0 - a_k) ** 2 + 4.0 * b * b)
    s = 1.0 + a_k + 2.0 * b
    return math.sqrt((s - r) * k / (2.0 * m)), math.sqrt((s + r) * k / (2.0 * m))


def mode_factors_stiffness(a_k: float, b: float) -> tuple[float, float]:
    """Eqs. (A11)-(A12): modal shape factors I = v_R/v_L of the in-phase (I_k1 > 0) and
    anti-phase (I_k2 < 0) modes with stiffness imbalance; I_k1*I_k2 = -1."""
    r = math.sqrt((1.0 - a_k) ** 2 + 4.0 * b * b)
    return (1.0 - a_k + r) / (2.0 * b), (1.0 - a_k - r) / (2.0 * b)


def omega_mass(a_m: float, b: float, k: float, m: float) -> tuple[float, float]:
    """Eq. (19): coupled gyros with right mass a_m*m (a'_m = 1/a_m), stiffness k, coupling b*k."""
    ap = 1.0 / a_m
    r = math.sqrt((1.0 - ap) ** 2 * (1.0 + b) ** 2 + 4.0 * ap * b * b)
    s = (1.0 + ap) * (1.0 + b)
    return math.sqrt((s - r) * k / (2.0 * m)), math.sqrt((s + r) * k / (2.0 * m))


def mode_factors_mass(a_m: float, b: float) -> tuple[float, float]:
    """Eqs. (A32)-(A33): modal shape factors with mass imbalance (I_m1 > 0, I_m2 < 0);
    I_m1*I_m2 = -a'_m = -1/a_m (the paper writes I_k1*I_k2 there: typo)."""
    ap = 1.0 / a_m
    r = math.sqrt((1.0 - ap) ** 2 * (1.0 + b) ** 2 + 4.0 * ap * b * b)
    return ((1.0 - ap) * (1.0 + b) + r) / (2.0 * b), ((1.0 - ap) * (1.0 + b) - r) / (2.0 * b)


def rho_k_coupled_novib(a_k: float, b: float) -> float:
    """Eq. (16): error ratio of coupled gyros with stiffness imbalance, no vibration, operated at
    the anti-phase resonance w2 of the imbalanced pair (mode 1 neglected):
    rho = -(I_k2 + 1)^2 / (2 + 2 I_k2^2)."""
    I2 = mode_factors_stiffness(a_k, b)[1]
    return -(I2 + 1.0) ** 2 / (2.0 + 2.0 * I2 * I2)


def rho_k_coupled_vib(a_k: float, b: float, alpha: float, phi: float = 0.0, exact: bool = False) -> float:
    """Eq. (17): in-phase error ratio from a vibration at w0 = wv = w2 (mode 1 and operating-force
    error neglected): rho = (1/2)(1 + 1/I_k2) * alpha * cos(phi), alpha = m a0/F0, phi the phase
    of the vibration acceleration relative to the operating force. ``exact`` uses the unapproximated
    modal coefficient (I_k2^2 - 1)/(1 + I_k2^2) of eq. (A15) instead of 1 + 1/I_k2 (A17).
    (The paper's 'cos(w2 t + phi)/cos(w2 t)' is read as the demodulated in-phase part cos(phi);
    sign: for the sense axis the Coriolis force is -2 m Omega x_dot, i.e. at phase pi w.r.t. the
    drive force when both are counted from the drive force.)"""
    I2 = mode_factors_stiffness(a_k, b)[1]
    c = (I2 * I2 - 1.0) / (1.0 + I2 * I2) if exact else 1.0 + 1.0 / I2
    return 0.5 * c * alpha * math.cos(phi)


def J_k(a_k: float, xi1: float) -> float:
    """Coefficient of eqs. (18)/(A26): J_k = sqrt((a_k - 1)^2/xi1^2 + 4)."""
    return math.sqrt((a_k - 1.0) ** 2 / xi1 ** 2 + 4.0)


def phi_k(a_k: float, xi1: float, paper: bool = False) -> float:
    """Phase lag of the imbalanced right gyro at w1: corrected arctan2(2 xi1, a_k - 1)
    (``paper=True``: the printed arctan(2 xi1 sqrt(a_k)/(a_k - 1)), which double counts sqrt(a_k))."""
    return math.atan2(2.0 * xi1 * (math.sqrt(a_k) if paper else 1.0), a_k - 1.0)


def rho_uncoupled_complex(ratio: float, xi1: float, alpha: float = 0.0, phi: float = 0.0) -> complex:
    """Exact complex error ratio of two uncoupled resonators (left nominal, resonance w1 and damping
    ratio xi1; right with stiffness ``ratio``*k), both driven at w1 by anti-phase operating forces,
    plus an in-phase vibration force alpha*e^{j phi} (relative to the left operating force):
    rho = K (1 + alpha e^{j phi}), K = (r - 1)/2, r = H_R/H_L = j 2 xi1/(ratio - 1 + j 2 xi1).
    The demodulated reading is 100*(1 + Re rho). Re K = 2/J_k^2 - 1/2 = sin(phi_k)/J_k - 1/2."""
    d = ratio - 1.0
    r = 2j * xi1 / (d + 2j * xi1)
    return 0.5 * (r - 1.0) * (1.0 + alpha * np.exp(1j * phi))


def rho_k_uncoupled(a_k: float, xi1: float, alpha: float = 0.0, phi: float = 0.0, paper: bool = False) -> float:
    """Eq. (18): in-phase error ratio of uncoupled gyros with stiffness imbalance operated at the
    left resonance w1 = w0 with a vibration at w1:
    rho = (sin(phi_k)/J_k - 1/2) (alpha cos(phi) + 1)   (paper form, quadrature part dropped);
    ``paper=False`` (default) uses the corrected phi_k and keeps the vibration's quadrature part,
    i.e. Re of :func:`rho_uncoupled_complex`."""
    if paper:
        c = math.sin(phi_k(a_k, xi1, True)) / J_k(a_k, xi1) - 0.5
        return c * (alpha * math.cos(phi) + 1.0)
    return float(np.real(rho_uncoupled_complex(a_k, xi1, alpha, phi)))


def rho_m_coupled_drive(a_m: float, b: float) -> float:
    """Eq. (20): driving forces, no vibration: (I_m2 - 1)^2/(2 + 2 a_m I_m2^2) - 1 (with the
    paper's reference v_i = 2 v_F02 built on the modal damping ratio xi2 of (A36))."""
    I2 = mode_factors_mass(a_m, b)[1]
    return (I2 - 1.0) ** 2 / (2.0 + 2.0 * a_m * I2 * I2) - 1.0


def rho_m_coupled_coriolis(a_m: float, b: float) -> float:
    """Eq. (21): Coriolis forces (F_R = -a_m F_L), no vibration: -1/2 - (1 + a_m) I_m2/(2 + 2 a_m I_m2^2)."""
    I2 = mode_factors_mass(a_m, b)[1]
    return -0.5 - (1.0 + a_m) * I2 / (2.0 + 2.0 * a_m * I2 * I2)


def rho_m_coupled_vib(a_m: float, b: float, alpha: float, phi: float = 0.0) -> float:
    """Eq. (22) (in-phase reading): (1 - (1 - a_m)/(2 sqrt(a_m)) + 1/(sqrt(a_m) I_m2)) alpha/2 cos(phi)."""
    I2 = mode_factors_mass(a_m, b)[1]
    sa = math.sqrt(a_m)
    return (1.0 - (1.0 - a_m) / (2.0 * sa) + 1.0 / (sa * I2)) * 0.5 * alpha * math.cos(phi)


def rho_m_uncoupled(a_m: float, xi1: float, alpha: float = 0.0, phi: float = 0.0, coriolis: bool = False) -> float:
    """Eqs. (23)/(24), evaluated exactly: uncoupled gyros, right mass a_m*m, operated at w1 = w0.
    Right transfer H_R/H_L = j 2 xi1/(1 - a_m + j 2 xi1) (right resonance sqrt(k/(a_m m)), same c).
    Driving forces (23): F_R = -F_L; Coriolis forces (24): F_R = -a_m F_L; vibration force on the
    right gyro a_m times that on the left. Returns Re(rho)."""
    r = 2j * xi1 / (1.0 - a_m + 2j * xi1)
    fr = a_m if coriolis else 1.0
    R = (1.0 + fr * r) / 2.0 - 0.5 * alpha * np.exp(1j * phi) * (1.0 - a_m * r)
    return float(np.real(R - 1.0))


def rho_c_uncoupled(a_c: float, alpha: float = 0.0, phi: float = 0.0) -> float:
    """Eq. (25) (in-phase reading): (1/(2 a_c) - 1/2)(alpha cos(phi) + 1), with alpha = m a0/F0
    (the paper prints a0/F0: dimension typo)."""
    return (0.5 / a_c - 0.5) * (alpha * math.cos(phi) + 1.0)


def eta_paper(V: float, d1: float, d2: float) -> float:
    """Eq. (12) as printed: eta = 3/2 V^2 (1/d1^2 - 1/d2^2)."""
    return 1.5 * V * V * (1.0 / d1 ** 2 - 1.0 / d2 ** 2)


def eta_corrected(V: float, d1: float, d2: float, same_freq: bool = False, rel_phase: float = 0.0) -> float:
    """Corrected eq. (12): vibration/rotation output ratio of the cubic capacitance term.
    The cubic coefficient of (A1) relative to the linear one is (1/d1^4 - 1/d2^4)/(1/d1^2 - 1/d2^2)
    = 1/d1^2 + 1/d2^2 (not the difference), so eta = 3/2 V^2 (1/d1^2 + 1/d2^2) for a vibration
    frequency away from w0 (B2, B3 filtered). If the vibration is at w0 (``same_freq``), the B3
    term (at w0 - 2 wv = -w0) is not filtered: with rel_phase the phase of the vibration
    displacement relative to the Coriolis displacement, eta = 3/2 V^2 (1/d1^2+1/d2^2)(1 + cos(2 rel_phase)/2)
    for the in-phase (rate) channel."""
    k3 = 1.0 / d1 ** 2 + 1.0 / d2 ** 2
    e = 1.5 * V * V * k3
    if same_freq:
        e *= 1.0 + 0.5 * math.cos(2.0 * rel_phase)
    return e


def ideal_sensitivity(p: TFGParams) -> tuple[float, float]:
    """Closed-form rate sensitivity of the ideal design (imbalance ratios ignored, 'tuned'
    stiffness, Coriolis back-action and the cubic capacitance term neglected): returns
    (amplitude of C_o per rad/s of input rate in F*s/rad, reference phase in rad).

    Drive at its anti-phase resonance w0: velocity amplitude F_d/c_d in phase with the drive force
    sin(w0 t); Coriolis force on the left sense mass -2 m_s Omega F_d/c_d sin(w0 t) (right:
    opposite); the sense anti-phase resonance at w0 turns it into y_L = +2 m_s Omega F_d/(c_d c_s w0)
    cos(w0 t) = -y_R; C_o = G (y_L - y_R), G = 4 eps_as (1/d1^2 - 1/d2^2). So C_o = S*Omega*cos(w0 t)
    with S = 4 G m_s F_d/(c_d c_s w0) and reference phase 0."""
    if p.stiffness != "tuned":
        raise ValueError("ideal_sensitivity needs stiffness='tuned' (both anti-phase modes at f0)")
    G = 4.0 * p.eps_as * (1.0 / p.d1 ** 2 - 1.0 / p.d2 ** 2)
    return 4.0 * G * p.m_s * p.F_d / (p.c_d * p.c_s * p.w0), 0.0


def analytic_calibration(p: TFGParams, fs: float = 200e3) -> Calibration:
    """Calibration from :func:`ideal_sensitivity` (independent of the simulation):
    phase 0, scale = (180/pi)/S deg/s per F."""
    S, ph = ideal_sensitivity(p)
    return Calibration(phase_rad=ph, scale=math.degrees(1.0) / S, fs=fs)


def eta_exact(V: float, d1: float, d2: float, same_freq: bool = False, rel_phase: float = 0.0,
              npts: int = 4096) -> float:
    """All-orders vibration/rotation ratio of the rate channel for a small Coriolis motion
    +-V0 cos(theta) on top of a common vibration displacement u of amplitude V (|V| < d1):
    C_o = f(V0 c + u) - f(-V0 c + u) -> 2 V0 cos(theta) f'(u) with f the per-gyro map (A1), so
    eta = <f'(u)>/f'(0) - 1 for a vibration at a frequency other than w0 (u = V cos(phi) averaged
    over phi) and eta = 2 <cos^2(theta) f'(V cos(theta + rel_phase))>/f'(0) - 1 at w0. Evaluated
    with the trapezoidal rule over one period (spectrally accurate). Its V^2 term is
    :func:`eta_corrected`."""
    a, c = d1 * d1, d2 * d2
    th = 2 * np.pi * np.arange(npts) / npts

    def fp(v):
        return (a + v * v) / (a - v * v) ** 2 - (c + v * v) / (c - v * v) ** 2

    f0 = fp(0.0)
    if same_freq:
        return float(2.0 * np.mean(np.cos(th) ** 2 * fp(V * np.cos(th + rel_phase))) / f0 - 1.0)
    return float(np.mean(fp(V * np.cos(th))) / f0 - 1.0)
