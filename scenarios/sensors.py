"""Synthetic IMU: what an inertial unit on the rear frame measures during a simulated ride.

Channels (units in the names): lateral acceleration in g (specific force along the rear-frame y
axis, gravity included, like an accelerometer), roll rate and yaw rate in deg/s (gyroscopes).
The default mounting is the paper's (Tomiati 2018, Figure 9): the top tube of the rear frame near
the steering axis, i.e. `bikes.linear.Sensor.default_for(bike)`.

Mounting position. A model outputs the lateral acceleration at its own sensor point (the reduced
model: the `Sensor` it was built with). For another point P on the rear frame, at (dx, dz) from the
model's sensor (benchmark axes: x forward, z down), rigid-body kinematics of the rear frame in the
linear approximation give

    a_y(P) = a_y(sensor) + dx psi'' - dz phi''        (gravity term -g phi identical at both points)

since the rear-frame angular velocity is (phi', 0, psi') to first order and the centripetal terms
omega x (omega x r) have no y component when the pitch rate is zero. This is exactly what the
reduced model computes for a sensor at P (its partial velocity `LinearMechanics.JS` is
[1, x, -z, 0, 0] on q' = (y', psi', phi', delta', beta')), so shifting is equivalent to rebuilding the
model with `Sensor(x_m, z_m)`; the test suite checks that. psi'' and phi'' are obtained here by
differentiating the yaw- and roll-rate outputs (4th-order central differences; at the 2 ms output
step the error at 8-10 Hz is ~1e-5 relative), which works for any model with the `SimulationResult`
interface. `Scenario.make_model` builds the model with the requested sensor directly (exact), so
`analysis.rides.run_scenario` shifts only for a model that cannot take a sensor.

Imperfections, all reproducible from `seed` (independent random streams per channel, so that
switching one on does not change another):
- white Gaussian sensor noise with the given standard deviation per channel (`noise_lateral_g`,
  `noise_gyro_deg_s`), independent from sample to sample;
- road roughness seen by the accelerometer (`roughness_rms_g`): white noise band-pass filtered
  (4th-order Butterworth, zero-phase `sosfiltfilt`) to `roughness_band_hz`, then scaled to exactly
  the requested RMS over the record. It is an additive measurement disturbance (vibration of the
  tube from rolling on rough tarmac, paper section 3.2: "oscillations of limited amplitude are
  probably due to noise and the rolling of the wheels on rough tarmac"); it does not excite the
  model. To excite the dynamics, use the random kicks of `scenarios.ride.Kicks`. The default band
  3-40 Hz is road wavelengths of 0.4-5 m at 15 m/s (f = v / wavelength).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from scenarios.profiles import check_number

NOISE, ROLL_NOISE, YAW_NOISE, ROUGHNESS, HEAD_NOISE, HEAD_ROUGHNESS = range(6)  # random stream numbers


@dataclass(frozen=True)
class SensorOptions:
    """Where the IMU (rear frame) and the head-tube accelerometer (twist body) sit, and how imperfect
    they are. x_m / z_m None: the model's own IMU point; head_tube_x_m / head_tube_z_m None: the
    default head-tube point (`bikes.linear.Sensor.head_tube_default_for`). Both accelerometers get
    the same noise and roughness levels, from independent random streams."""

    x_m: float | None = None
    z_m: float | None = None
    noise_lateral_g: float = 0.0
    noise_gyro_deg_s: float = 0.0
    roughness_rms_g: float = 0.0
    roughness_band_hz: tuple[float, float] = (3.0, 40.0)
    seed: int = 0
    head_tube_x_m: float | None = None
    head_tube_z_m: float | None = None

    def __post_init__(self):
        for prefix in ("", "head_tube_"):
            if getattr(self, f"{prefix}x_m") is not None:
                check_number(getattr(self, f"{prefix}x_m"), f"sensor.{prefix}x_m", -1.0, 3.0, unit="m")
            if getattr(self, f"{prefix}z_m") is not None:
                check_number(getattr(self, f"{prefix}z_m"), f"sensor.{prefix}z_m", -2.5, 0.0,
                             unit="m (z down: a point above the road is < 0)")
        check_number(self.noise_lateral_g, "sensor.noise_lateral_g", 0.0, 10.0, unit="g")
        check_number(self.noise_gyro_deg_s, "sensor.noise_gyro_deg_s", 0.0, 1000.0, unit="deg/s")
        check_number(self.roughness_rms_g, "sensor.roughness_rms_g", 0.0, 10.0, unit="g")
        band = tuple(self.roughness_band_hz)
        if len(band) != 2:
            raise ValueError(f"sensor.roughness_band_hz must be [low, high] in Hz, got {self.roughness_band_hz!r}")
        lo = check_number(band[0], "sensor.roughness_band_hz[0]", 0.0, 1000.0, low_open=True, unit="Hz")
        hi = check_number(band[1], "sensor.roughness_band_hz[1]", lo, 1000.0, low_open=True, unit="Hz")
        object.__setattr__(self, "roughness_band_hz", (lo, hi))
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"sensor.seed must be an integer >= 0, got {self.seed!r}")

    @property
    def moved(self) -> bool:
        return self.x_m is not None or self.z_m is not None

    def to_dict(self) -> dict:
        return {"x_m": self.x_m, "z_m": self.z_m, "noise_lateral_g": self.noise_lateral_g,
                "noise_gyro_deg_s": self.noise_gyro_deg_s, "roughness_rms_g": self.roughness_rms_g,
                "roughness_band_hz": list(self.roughness_band_hz), "seed": int(self.seed),
                "head_tube_x_m": self.head_tube_x_m, "head_tube_z_m": self.head_tube_z_m}


@dataclass
class ImuSignals:
    """Measured channels on the time grid of the simulation (units in the names)."""

    t_s: np.ndarray
    speed_m_s: np.ndarray
    lateral_acceleration_g: np.ndarray
    roll_rate_deg_s: np.ndarray
    yaw_rate_deg_s: np.ndarray
    true_lateral_acceleration_g: np.ndarray  # at the mounting point, before noise and roughness
    position: str = ""
    options: SensorOptions = field(default_factory=SensorOptions)
    # the second accelerometer, on the twist body (None: the model has none), with noise and roughness
    head_tube_lateral_acceleration_g: np.ndarray | None = None
    channels: dict = field(default_factory=dict)  # `SimulationResult.sensors`: body and point of each

    @property
    def sample_rate_hz(self) -> float:
        return 1.0 / float(np.median(np.diff(self.t_s))) if self.t_s.size > 1 else math.nan

    def to_dict(self) -> dict:
        return {"position": self.position, "options": self.options.to_dict(), "n_samples": int(self.t_s.size),
                "sample_rate_hz": self.sample_rate_hz, "channels": self.channels}


def rng_for(seed: int, stream: int) -> np.random.Generator:
    """Independent reproducible generator number `stream` of `seed`."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(stream)]))


def white_noise(n: int, std: float, seed: int, stream: int = NOISE) -> np.ndarray:
    """n samples of zero-mean Gaussian noise of standard deviation `std` (0 -> zeros)."""
    if std == 0:
        return np.zeros(n)
    return rng_for(seed, stream).normal(0.0, std, n)


def band_limited_noise(n: int, dt_s: float, rms: float, band_hz: tuple[float, float], seed: int,
                       stream: int = ROUGHNESS) -> np.ndarray:
    """Zero-phase 4th-order Butterworth band-pass of white noise, scaled to exactly `rms`."""
    from scipy.signal import butter, sosfiltfilt

    if rms == 0 or n < 2:
        return np.zeros(n)
    nyquist = 0.5 / dt_s
    lo, hi = band_hz
    if hi >= 0.95 * nyquist:
        raise ValueError(f"sensor.roughness_band_hz upper edge must be below 0.95 x Nyquist = {0.95 * nyquist:.1f} Hz "
                         f"at the {dt_s * 1e3:g} ms output step, got {hi:g} Hz")
    sos = butter(4, [lo, hi], btype="bandpass", fs=1.0 / dt_s, output="sos")
    pad = int(min(n - 1, 3 * round(1.0 / (lo * dt_s))))  # burn-in so the ends are stationary
    w = rng_for(seed, stream).normal(0.0, 1.0, n + 2 * pad)
    x = sosfiltfilt(sos, w)[pad:pad + n]
    r = float(np.sqrt(np.mean(x * x)))
    return x * (rms / r) if r > 0 else x


def shifted_lateral_acceleration_g(result, dx_m: float, dz_m: float, gravity_m_s2: float = 9.81) -> np.ndarray:
    """The model's lateral acceleration moved by (dx, dz) on the rear frame (see the module doc)."""
    a = np.asarray(result.lateral_acceleration_g, float)
    if dx_m == 0 and dz_m == 0 or a.size < 3:
        return a.copy()
    t = np.asarray(result.t_s, float)
    psi_dd = derivative(t, np.asarray(result.yaw_rate_rad_s, float))
    phi_dd = derivative(t, np.asarray(result.roll_rate_rad_s, float))
    return a + (dx_m * psi_dd - dz_m * phi_dd) / gravity_m_s2


def derivative(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """dy/dt by 4th-order finite differences on a uniform grid (central inside, one-sided 5-point
    stencils at the two first and last samples; relative error ~(w h)^4 / 30 at angular frequency w:
    4e-6 at 8.5 Hz and h = 2 ms); `numpy.gradient` (2nd order) on a non-uniform or short grid."""
    d = np.gradient(y, t, edge_order=2) if y.size >= 3 else np.zeros_like(y)
    h = np.diff(t)
    if y.size >= 5 and np.allclose(h, h[0], rtol=1e-6, atol=0):
        h0 = h[0]
        d[2:-2] = (y[:-4] - 8 * y[1:-3] + 8 * y[3:-1] - y[4:]) / (12 * h0)
        d[0] = (-25 * y[0] + 48 * y[1] - 36 * y[2] + 16 * y[3] - 3 * y[4]) / (12 * h0)
        d[1] = (-3 * y[0] - 10 * y[1] + 18 * y[2] - 6 * y[3] + y[4]) / (12 * h0)
        d[-1] = (25 * y[-1] - 48 * y[-2] + 36 * y[-3] - 16 * y[-4] + 3 * y[-5]) / (12 * h0)
        d[-2] = (3 * y[-1] + 10 * y[-2] - 18 * y[-3] + 6 * y[-4] - y[-5]) / (12 * h0)
    return d


def imu_signals(result, options: SensorOptions | None = None, model_sensor=None, bike=None) -> ImuSignals:
    """What the IMU measures during `result` (a `bikes.result.SimulationResult`).

    `model_sensor` (a `bikes.linear.Sensor`) is the point at which `result.lateral_acceleration_g`
    was computed; needed only when `options` moves the IMU (x_m / z_m); if missing, the default
    sensor of `bike` (`Sensor.default_for(bike)`) is assumed, which is what the models use unless
    told otherwise."""
    opts = options or SensorOptions()
    t = np.asarray(result.t_s, float)
    g = 9.81
    if bike is not None:
        g = bike.geometry.gravity_m_s2
    position = result.sensor or "model sensor"
    if opts.moved:
        if model_sensor is None:
            if bike is None:
                raise ValueError("moving the IMU (sensor.x_m / sensor.z_m) needs the model's sensor point: "
                                 "pass model_sensor= or bike=")
            from bikes.linear import Sensor

            model_sensor = Sensor.default_for(bike)
        x = model_sensor.x_m if opts.x_m is None else opts.x_m
        z = model_sensor.z_m if opts.z_m is None else opts.z_m
        true_acc = shifted_lateral_acceleration_g(result, x - model_sensor.x_m, z - model_sensor.z_m, g)
        position = (f"IMU on the rear frame at x = {x:.3f} m, height {-z:.3f} m (shifted by rigid-body "
                    f"kinematics from the model's sensor at x = {model_sensor.x_m:.3f} m, "
                    f"height {-model_sensor.z_m:.3f} m)")
    else:
        true_acc = np.asarray(result.lateral_acceleration_g, float).copy()
    n = t.size
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    lat = true_acc + white_noise(n, opts.noise_lateral_g, opts.seed, NOISE)
    if opts.roughness_rms_g > 0:
        lat = lat + band_limited_noise(n, dt, opts.roughness_rms_g, opts.roughness_band_hz, opts.seed, ROUGHNESS)
    head = _head_tube_channel(result, opts, n, dt)
    gyro = opts.noise_gyro_deg_s
    roll = np.degrees(np.asarray(result.roll_rate_rad_s, float)) + white_noise(n, gyro, opts.seed, ROLL_NOISE)
    yaw = np.degrees(np.asarray(result.yaw_rate_rad_s, float)) + white_noise(n, gyro, opts.seed, YAW_NOISE)
    return ImuSignals(t_s=t, speed_m_s=np.asarray(result.speed_m_s, float), lateral_acceleration_g=lat,
                      roll_rate_deg_s=roll, yaw_rate_deg_s=yaw, true_lateral_acceleration_g=true_acc,
                      position=position, options=opts, head_tube_lateral_acceleration_g=head,
                      channels=dict(getattr(result, "sensors", None) or {}))


def _head_tube_channel(result, opts: SensorOptions, n: int, dt_s: float) -> np.ndarray | None:
    """The model's head-tube output with the options' noise and roughness (own random streams)."""
    head = result.outputs.get("head_tube_lateral_acceleration_g")
    if head is None:
        return None
    out = np.asarray(head, float) + white_noise(n, opts.noise_lateral_g, opts.seed, HEAD_NOISE)
    if opts.roughness_rms_g > 0:
        out = out + band_limited_noise(n, dt_s, opts.roughness_rms_g, opts.roughness_band_hz, opts.seed,
                                       HEAD_ROUGHNESS)
    return out
