"""A real robot's imperfections and its placement, drawn from a seeded generator.

>>> noise_level("none") == Noise()
True
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError


@dataclass(frozen=True)
class Noise:
    """Imperfections of a real robot and of its placement; every draw comes from a seeded rng.

    ``speed_sd`` a robot's speed error (fraction, drawn once per robot), ``latency_s`` the largest
    delay before a pivot turn, ``sensor_mm`` how far the sensors sit off their nominal place (drawn
    once per robot: mounting and calibration), ``color_error`` the chance
    of one wrong color reading, ``miss_p`` the chance of not noticing an intersection (thesis MI),
    ``place_mm`` / ``place_deg`` the placement error, ``overshoot_sd`` the coast length error
    (fraction).
    """

    speed_sd: float = 0.0
    latency_s: float = 0.0
    sensor_mm: float = 0.0
    color_error: float = 0.0
    miss_p: float = 0.0
    place_mm: float = 0.0
    place_deg: float = 0.0
    overshoot_sd: float = 0.0


#: Named noise levels: ``none`` (an ideal robot), ``default`` (a calibrated robot), ``high``.
NOISE_LEVELS: dict[str, Noise] = {
    "none": Noise(),
    "default": Noise(speed_sd=0.015, latency_s=0.05, sensor_mm=0.3, color_error=0.001, miss_p=0.01,
                     place_mm=1.5, place_deg=3.0, overshoot_sd=0.04),
    "high": Noise(speed_sd=0.04, latency_s=0.15, sensor_mm=0.8, color_error=0.005, miss_p=0.05,
                  place_mm=3.0, place_deg=7.0, overshoot_sd=0.1),
}


def noise_level(level: str | Noise) -> Noise:
    """A :class:`Noise` by name (or itself).

    >>> noise_level("loud")
    Traceback (most recent call last):
    ozonav.errors.ConfigError: unknown noise level 'loud'; known: none, default, high
    """
    if isinstance(level, Noise):
        return level
    if level not in NOISE_LEVELS:
        raise ConfigError(f"unknown noise level {level!r}; known: {', '.join(NOISE_LEVELS)}")
    return NOISE_LEVELS[level]


__all__ = ["Noise", "NOISE_LEVELS", "noise_level"]
