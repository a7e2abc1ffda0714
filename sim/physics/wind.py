"""Wind: a steady vector plus seeded gusts, as a pure function of time.

`Wind(steady_ned_m_s, gust_sigma_m_s, gust_tau_s, seed).sample(t)` returns
the air velocity (north, east, down) in m/s at sim time `t` seconds. The
same parameters give the same wind at the same `t`, whatever order or rate
it is asked in, so lockstep runs and replays agree.

Gusts are a first-order Gauss-Markov (Dryden-like) process per axis with
standard deviation sigma and correlation time tau: an exact AR(1) sequence
on knots h apart, x[k+1] = rho x[k] + sigma sqrt(1 - rho^2) n[k], with
h = max(tau / 20, 0.02 s), rho = exp(-h / tau) and n ~ N(0, 1) from a
private generator seeded with `seed`; linearly interpolated between knots
so the air is continuous. The knots are generated in order on first need
and kept (a memo: the value at `t` depends only on the parameters, never
on earlier calls). Vertical gusts get half the horizontal sigma, roughly
what the MIL-F-8785C low-altitude model gives near 10 m (sigma_w / sigma_u = (0.177 + 0.000823 h_ft)^0.4 ~ 0.5).
"""

from __future__ import annotations

import math
import random
from array import array
from dataclasses import dataclass, field

from companion.core.errors import InvalidInput

VERTICAL_SIGMA_RATIO = 0.5
KNOTS_PER_TAU = 20
MIN_KNOT_SPACING_S = 0.02


@dataclass(frozen=True)
class Wind:
    steady_ned_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_sigma_m_s: float = 0.0
    gust_tau_s: float = 2.0
    seed: int = 0
    _memo: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            steady = tuple(float(x) for x in self.steady_ned_m_s)
        except (TypeError, ValueError):
            raise InvalidInput("steady_ned_m_s", self.steady_ned_m_s, "need 3 numbers") from None
        if len(steady) != 3 or not all(math.isfinite(x) for x in steady):
            raise InvalidInput("steady_ned_m_s", self.steady_ned_m_s, "need 3 finite numbers")
        object.__setattr__(self, "steady_ned_m_s", steady)
        if not (math.isfinite(self.gust_sigma_m_s) and self.gust_sigma_m_s >= 0):
            raise InvalidInput("gust_sigma_m_s", self.gust_sigma_m_s, "must be finite and >= 0")
        if not (math.isfinite(self.gust_tau_s) and self.gust_tau_s > 0):
            raise InvalidInput("gust_tau_s", self.gust_tau_s, "must be finite and > 0")
        # Knots every tau/20, but no closer than MIN_KNOT_SPACING_S so that a tiny tau
        # cannot eat memory (the knots stay exact AR(1) samples either way).
        h = max(self.gust_tau_s / KNOTS_PER_TAU, MIN_KNOT_SPACING_S)
        rho = math.exp(-h / self.gust_tau_s)
        sigmas = (self.gust_sigma_m_s, self.gust_sigma_m_s,
                  self.gust_sigma_m_s * VERTICAL_SIGMA_RATIO)
        rng = random.Random(self.seed)   # private generator: no global random state
        knots = tuple(array("d", [sig * rng.gauss(0.0, 1.0)]) for sig in sigmas)  # stationary start
        object.__setattr__(self, "_memo", {
            "h": h, "rho": rho, "kick": tuple(sig * math.sqrt(1.0 - rho * rho) for sig in sigmas),
            "rng": rng, "knots": knots})

    def _extend(self, last: int) -> None:
        memo = self._memo
        rho, kick, gauss = memo["rho"], memo["kick"], memo["rng"].gauss
        kn, ke, kd = memo["knots"]
        while len(kn) <= last:
            kn.append(rho * kn[-1] + kick[0] * gauss(0.0, 1.0))
            ke.append(rho * ke[-1] + kick[1] * gauss(0.0, 1.0))
            kd.append(rho * kd[-1] + kick[2] * gauss(0.0, 1.0))

    def sample(self, t: float) -> tuple[float, float, float]:
        """Air velocity NED (m/s) at sim time t (s); t < 0 is taken as 0."""
        if not math.isfinite(t):
            raise InvalidInput("t", t, "must be finite")
        n0, e0, d0 = self.steady_ned_m_s
        if self.gust_sigma_m_s == 0.0:
            return (n0, e0, d0)
        memo = self._memo
        u = max(t, 0.0) / memo["h"]
        k = int(u)
        f = u - k
        kn, ke, kd = memo["knots"]
        if k + 1 >= len(kn):
            self._extend(k + 1)
        g = 1.0 - f
        return (n0 + g * kn[k] + f * kn[k + 1],
                e0 + g * ke[k] + f * ke[k + 1],
                d0 + g * kd[k] + f * kd[k + 1])

    @property
    def is_calm(self) -> bool:
        return self.gust_sigma_m_s == 0.0 and self.steady_ned_m_s == (0.0, 0.0, 0.0)
