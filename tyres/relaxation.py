"""First-order tyre relaxation (Tomiati, Colombo, Magnani 2018, eqs. 4-5).

    (sigma_alpha / v) d(alpha)/dt + alpha = alpha_hat
    (sigma_gamma / v) d(gamma)/dt + gamma = gamma_hat

``alpha_hat``/``gamma_hat`` [rad] are the kinematic (instantaneous) angles
computed by the vehicle model; ``alpha``/``gamma`` [rad] are the lagged
angles the tyre characteristics see; ``sigma`` [m] is the relaxation length
and ``v`` [m/s] the forward speed.  The lag is a distance: the tyre
relaxes over sigma metres of travel, so at v = 0 nothing changes.

Design choice: sigma must be > 0.  The limit sigma -> 0 is not a stiff
version of this ODE but a different model (alpha = alpha_hat, no state);
callers wanting it should use the instantaneous tyre instead of adding a
Relaxation state.  Reversing (v < 0) makes the lag unstable and is rejected.
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as v

__all__ = ["Relaxation"]

_INSTANT_HINT = (
    "; sigma -> 0 means no lag: use an instantaneous tyre (alpha = alpha_hat, "
    "gamma = gamma_hat, no relaxation state) instead of Relaxation"
)


class Relaxation:
    """Relaxation lengths ``sigma_alpha_m``, ``sigma_gamma_m`` [m], both finite and > 0."""

    def __init__(self, sigma_alpha_m: float, sigma_gamma_m: float) -> None:
        self._sigma = {}
        for which, name, value in (("alpha", "sigma_alpha_m", sigma_alpha_m),
                                   ("gamma", "sigma_gamma_m", sigma_gamma_m)):
            try:
                self._sigma[which] = v.positive(name, value, "m")
            except ValueError as exc:
                raise ValueError(str(exc) + _INSTANT_HINT) from None
        # 1/sigma [1/m], so rate() is one multiply per call.
        self._inv_sigma = {k: 1.0 / s for k, s in self._sigma.items()}

    @property
    def sigma_alpha_m(self) -> float:
        """Side-slip relaxation length [m]."""
        return self._sigma["alpha"]

    @property
    def sigma_gamma_m(self) -> float:
        """Camber relaxation length [m]."""
        return self._sigma["gamma"]

    def _inv(self, which: str) -> float:
        try:
            return self._inv_sigma[which]
        except (KeyError, TypeError):
            raise ValueError(f'which must be "alpha" or "gamma" (got {which!r})') from None

    def rate(self, angle_rad, target_rad, speed_m_s, which: str = "alpha"):
        """d(angle)/dt [rad/s] = (v / sigma) (target - angle), eq. 4 or 5.

        ``angle_rad`` is the lagged state (alpha or gamma), ``target_rad`` the
        kinematic angle (alpha_hat or gamma_hat), ``speed_m_s`` >= 0 finite.
        Works on floats (float out) and on broadcastable arrays.
        """
        inv = self._inv(which)
        if type(speed_m_s) is float or type(speed_m_s) is int:
            # plain-number fast path (called from integrator right-hand sides)
            if not 0.0 <= speed_m_s < math.inf:
                raise ValueError(f"speed_m_s must be a finite number >= 0 m/s (got {speed_m_s!r})")
            if type(angle_rad) is float and type(target_rad) is float:
                return speed_m_s * inv * (target_rad - angle_rad)
        speed = np.asarray(speed_m_s, dtype=float)
        if not np.all((speed >= 0.0) & np.isfinite(speed)):
            raise ValueError(f"speed_m_s must be a finite number >= 0 m/s (got {speed_m_s!r})")
        out = speed * inv * (np.asarray(target_rad, dtype=float) - np.asarray(angle_rad, dtype=float))
        return out[()] if out.ndim == 0 else out

    def time_constant_s(self, speed_m_s: float, which: str = "alpha") -> float:
        """Lag time constant sigma/v [s]; ``inf`` at v = 0."""
        inv = self._inv(which)
        speed = float(speed_m_s)
        if not 0.0 <= speed < math.inf:
            raise ValueError(f"speed_m_s must be a finite number >= 0 m/s (got {speed_m_s!r})")
        return math.inf if speed == 0.0 else 1.0 / (speed * inv)

    def __repr__(self) -> str:
        return f"Relaxation(sigma_alpha_m={self.sigma_alpha_m!r}, sigma_gamma_m={self.sigma_gamma_m!r})"
