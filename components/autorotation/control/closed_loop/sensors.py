"""The flare's sensors: a laser rangefinder (altimeter), an accelerometer along the rotor axis and a
rotor-speed sensor, each a pure function of (true value, sensor draw, noise) evaluated on arrays over
Monte Carlo samples; and their nominal figures with the datasheet each comes from.

Sensor models (SI units; "sigma" a standard deviation, "half-width" of a uniform band):

* altimeter: z = h(t - latency) + b_h + n_h,  n_h ~ N(0, sigma_h^2) white, b_h ~ U(-b, b) one per
  descent, a new reading every 1/f_alt s, and a reading lost with probability p_drop (the filter
  then skips its update: the SF11's own "hold last result" on a lost signal);
* accelerometer: the specific force along the rotor axis f = (T + D_stage)/m = a_v + g (what a
  proof mass senses: gravity is not felt), z = f + b_a + n_a, n_a ~ N(0, sigma_a^2) with sigma_a =
  the noise density x sqrt(f_s / 2) (white noise over the Nyquist band), b_a ~ U(-b, b);
* rotor speed: z = omega (1 + n_w), n_w ~ N(0, sigma_w^2) (a Hall pick-up on the hub).

Nominal figures (:data:`NOMINAL`) and where they come from:

=================  ===========================  =================================================
figure             value                        source
=================  ===========================  =================================================
altimeter range    120 m                        LightWare SF11/C product manual (menu j: 1-120 m)
altimeter noise    sigma 0.05 m                 SF11/C accuracy +-0.1 m taken as 2 sigma
                                                (typical, unverified)
altimeter bias     +-0.1 m                      the same +-0.1 m as a per-unit offset (typical,
                                                unverified)
altimeter rate     20 Hz                        SF11/C (typical, unverified); Garmin LIDAR-Lite v3:
                                                up to 500 Hz but 40 m range only
altimeter latency  50 ms                        one 20 Hz frame plus transport (typical, unverified)
dropouts           2 % of readings              typical, unverified (the SF11/C manual describes
                                                intermittent loss near its limit and over water)
accel. noise       230 ug/sqrt(Hz)              TDK InvenSense ICM-20948 datasheet DS-000189 rev
                                                1.3, table 2 (noise spectral density)
accel. bias        +-50 mg                      ICM-20948 table 2, zero-g initial tolerance,
                                                board level
accel. rate        100 Hz                       the loop's rate (ICM-20948 output data rate up to
                                                1.125 kHz, table 2)
rotor speed noise  sigma 0.5 %                  typical, unverified (one Hall pulse per blade)
=================  ===========================  =================================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .actuator import check_numbers

G0_MG = 9.80665e-3  # m/s^2 per milli-g


@dataclass(frozen=True)
class SensorSpec:
    """Sensor figures (module docstring; SI units).  ``perfect=True``: the estimator sees the true
    state (every other field ignored)."""

    alt_noise_m: float = 0.05
    alt_bias_m: float = 0.10
    alt_rate_hz: float = 20.0
    alt_latency_s: float = 0.05
    alt_dropout: float = 0.02
    alt_range_m: float = 120.0
    accel_noise_density: float = 230e-6 * 9.80665     # m/s^2 / sqrt(Hz)
    accel_bias_m_s2: float = 50.0 * G0_MG
    omega_noise: float = 0.005
    perfect: bool = False

    def __post_init__(self):
        check_numbers(self, skip=("perfect",))
        if not 0.0 < self.alt_rate_hz <= 1000.0:
            raise ValueError(f"alt_rate_hz must lie in (0, 1000] Hz, got {self.alt_rate_hz!r}")
        if self.alt_dropout >= 1.0:
            raise ValueError(f"alt_dropout must lie in [0, 1), got {self.alt_dropout!r}")

    def scaled(self, grade: float) -> "SensorSpec":
        """The sensor set with every error (noise, bias, latency, dropouts) multiplied by ``grade``
        (0: perfect figures, 1: nominal, 2: twice as bad); the rates stay."""
        return replace(self, alt_noise_m=self.alt_noise_m * grade, alt_bias_m=self.alt_bias_m * grade,
                       alt_latency_s=self.alt_latency_s * grade,
                       alt_dropout=min(self.alt_dropout * grade, 0.99),
                       accel_noise_density=self.accel_noise_density * grade,
                       accel_bias_m_s2=self.accel_bias_m_s2 * grade, omega_noise=self.omega_noise * grade)

    def accel_sigma(self, dt_s: float, xp=math) -> float:
        """White-noise standard deviation (m/s^2) of one accelerometer sample at the rate 1/dt
        (``xp``: the namespace of sqrt, math for numbers, casadi for the generated C)."""
        return self.accel_noise_density * xp.sqrt(0.5 / dt_s)


NOMINAL = SensorSpec()
PERFECT = SensorSpec(perfect=True)


def draw_biases(spec: SensorSpec, n: int, rng: np.random.Generator) -> dict:
    """Per-descent sensor biases, uniform on their bands: altimeter (m), accelerometer (m/s^2)."""
    return dict(alt_bias_m=rng.uniform(-spec.alt_bias_m, spec.alt_bias_m, n),
                accel_bias_m_s2=rng.uniform(-spec.accel_bias_m_s2, spec.accel_bias_m_s2, n))


def altimeter(h_delayed, bias, noise_unit, lost, spec: SensorSpec, xp=np):
    """(reading m, valid) from the height ``latency`` ago (``h_delayed``), the sample's bias, a unit
    normal draw and a lost-reading flag; a reading beyond the range is invalid too."""
    z = h_delayed + bias + spec.alt_noise_m * noise_unit
    return z, xp.logical_and(xp.logical_not(lost), h_delayed <= spec.alt_range_m)


def accelerometer(specific_force, bias, noise_unit, spec: SensorSpec, dt_s: float, xp=math):
    """Reading (m/s^2) of the specific force along the rotor axis (module docstring)."""
    return specific_force + bias + spec.accel_sigma(dt_s, xp) * noise_unit


def rotor_speed(omega, noise_unit, spec: SensorSpec):
    """Reading (rad/s) of the rotor speed."""
    return omega * (1.0 + spec.omega_noise * noise_unit)
