"""Reference unit: the sampling flight path of section 3.4 as eta_r(t) with analytic derivatives."""
from .model import PRESETS, SamplingPath

__all__ = ["PRESETS", "SamplingPath"]
