"""The engine-speed schedule of a run-up: a ramp from one speed to another as one transient.

The reference speed w(t) holds the start speed w_0 for ``hold_s``, then accelerates
at the rate alpha to the end speed w_1 and holds it. The acceleration rises and falls
smoothly over ``blend_s`` (a raised cosine, so the reference has a continuous
acceleration and the governor's feed-forward torque J alpha no step):

    a(t) = alpha g(t - hold_s),  g(tau) = (1 - cos(pi tau / b)) / 2       for 0 <= tau < b,
                                        1                                  for b <= tau < D - b,
                                        (1 - cos(pi (D - tau) / b)) / 2    for D - b <= tau < D,
                                        0                                  otherwise,

with D the ramp duration. The integral of g over the ramp is D - b, so the speed change
is alpha (D - b) = w_1 - w_0: D = (w_1 - w_0) / alpha + b for a given rate, or
alpha = (w_1 - w_0) / (D - b) for a given duration. w(t) and the angle phi(t) = int w dt
are integrated in closed form (the integral of the raised cosine,
int_0^tau g = tau / 2 - b / (2 pi) sin(pi tau / b)). SI units inside: rad/s, rad/s^2, s.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

RPM = 2.0 * math.pi / 60.0  # rad/s per r/min


def _check(name: str, value, low: float = 0.0, strict: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or (value <= low if strict else value < low):
        raise ValueError(f"{name} must be a finite number {'>' if strict else '>='} {low:g}, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class SpeedRamp:
    """A speed ramp (module docstring). start, end: engine speeds [rad/s] (> 0; end < start
    is a run-down); rate: |acceleration| alpha [rad/s^2] of the constant part; hold_s [s]:
    time at the start speed before the ramp; blend_s [s]: rise and fall time b of the
    acceleration (0: a sudden change of acceleration)."""

    start: float
    end: float
    rate: float
    hold_s: float = 0.0
    blend_s: float = 0.0

    def __post_init__(self) -> None:
        _check("ramp start speed [rad/s]", self.start)
        _check("ramp end speed [rad/s]", self.end)
        _check("ramp rate [rad/s^2]", self.rate)
        _check("ramp hold_s [s]", self.hold_s, strict=False)
        _check("ramp blend_s [s]", self.blend_s, strict=False)
        if self.end == self.start:
            raise ValueError(f"ramp end speed must differ from its start speed (both {self.start:g} rad/s)")
        if not self.ramp_s > 2.0 * self.blend_s:
            raise ValueError(f"ramp blend_s = {self.blend_s:g} s is too long for a ramp of "
                             f"{self.ramp_s - self.blend_s:g} s at constant rate (blend_s must be < that)")

    @classmethod
    def from_rpm(cls, start_rpm: float, end_rpm: float, *, rate_rpm_per_s: float | None = None,
                 duration_s: float | None = None, hold_s: float = 0.0, blend_s: float = 0.0) -> "SpeedRamp":
        """The ramp from start_rpm to end_rpm [r/min], given either its rate [r/min per s] or its
        duration D [s] (hold excluded, blends included); exactly one of them."""
        if (rate_rpm_per_s is None) == (duration_s is None):
            raise ValueError("give exactly one of rate_rpm_per_s and duration_s")
        start = _check("ramp start speed [r/min]", start_rpm) * RPM
        end = _check("ramp end speed [r/min]", end_rpm) * RPM
        blend = _check("ramp blend_s [s]", blend_s, strict=False)
        if rate_rpm_per_s is not None:
            rate = _check("ramp rate [r/min per s]", rate_rpm_per_s) * RPM
        else:
            d = _check("ramp duration_s [s]", duration_s)
            if not d > 2.0 * blend:
                raise ValueError(f"ramp duration_s = {d:g} s must be > 2 blend_s = {2.0 * blend:g} s")
            rate = abs(end - start) / (d - blend)
        return cls(start, end, rate, hold_s, blend)

    @property
    def sign(self) -> float:
        """+1 for a run-up, -1 for a run-down."""
        return 1.0 if self.end > self.start else -1.0

    @property
    def ramp_s(self) -> float:
        """Duration D [s] of the ramp (blends included, hold excluded)."""
        return abs(self.end - self.start) / self.rate + self.blend_s

    @property
    def end_s(self) -> float:
        """Time [s] at which the end speed is reached."""
        return self.hold_s + self.ramp_s

    def _g(self, tau: float) -> float:
        b, d = self.blend_s, self.ramp_s
        if tau <= 0.0 or tau >= d:
            return 0.0
        if tau < b:
            return 0.5 * (1.0 - math.cos(math.pi * tau / b))
        if tau > d - b:
            return 0.5 * (1.0 - math.cos(math.pi * (d - tau) / b))
        return 1.0

    def _int_g(self, tau: float) -> float:
        """int_0^tau g [s]."""
        b, d = self.blend_s, self.ramp_s
        tau = min(max(tau, 0.0), d)

        def rise(x):  # int_0^x of the raised-cosine rise
            return 0.5 * x - b / (2.0 * math.pi) * math.sin(math.pi * x / b) if b > 0 else 0.0

        if tau <= b:
            return rise(tau)
        if tau <= d - b:
            return rise(b) + (tau - b)
        return (d - b) - rise(d - tau)

    def _rise2(self, x: float) -> float:
        """int_0^x int_0^s g [s^2] on the rise: x^2 / 4 + b^2 / (2 pi^2) (cos(pi x / b) - 1)."""
        b = self.blend_s
        return 0.25 * x * x + b * b / (2.0 * math.pi ** 2) * (math.cos(math.pi * x / b) - 1.0) if b > 0 else 0.0

    def _int2_g(self, tau: float) -> float:
        """int_0^tau int_0^s g ds' ds [s^2] (closed form, piece by piece)."""
        b, d = self.blend_s, self.ramp_s
        if tau <= 0.0:
            return 0.0
        if tau <= b:
            return self._rise2(tau)
        c = self._rise2(b) + self._int_g(b) * (min(tau, d - b) - b) + 0.5 * (min(tau, d - b) - b) ** 2
        if tau <= d - b:
            return c
        x = min(tau, d)  # the fall: int_g(s) = (d - b) - rise(d - s)
        c += (d - b) * (x - (d - b)) - (self._rise2(b) - self._rise2(d - x))
        return c + (d - b) * max(tau - d, 0.0)

    def speed(self, t: float) -> float:
        """Reference speed w(t) [rad/s]."""
        return self.start + self.sign * self.rate * self._int_g(t - self.hold_s)

    def acceleration(self, t: float) -> float:
        """Reference acceleration dw/dt [rad/s^2]."""
        return self.sign * self.rate * self._g(t - self.hold_s)

    def angle(self, t: float) -> float:
        """Reference angle phi(t) = int_0^t w dt' [rad] (phi(0) = 0)."""
        return self.start * t + self.sign * self.rate * self._int2_g(t - self.hold_s)

    def meta(self) -> dict:
        """JSON-able description (r/min and s, for metadata.json)."""
        return {"start_rpm": self.start / RPM, "end_rpm": self.end / RPM, "rate_rpm_per_s": self.rate / RPM,
                "hold_s": self.hold_s, "blend_s": self.blend_s, "ramp_s": self.ramp_s, "end_s": self.end_s}
