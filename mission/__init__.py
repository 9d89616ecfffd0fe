"""The sampling mission's analysis, beside the generic master: its metrics (tracking, pick-up response,
adaptation, saturation), the paper's figures 3-6, and the recognition of a pick-up."""
from .run import MissionMetrics, run_mission

__all__ = ["MissionMetrics", "run_mission"]
