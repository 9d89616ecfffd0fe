"""Controller unit: the speed-gradient adaptive controller of eqs (19)-(31) and a fixed-gain PID baseline."""
from .adaptive import AdaptiveController
from .pid import PIDController

__all__ = ["AdaptiveController", "PIDController"]
