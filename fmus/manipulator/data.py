"""The arm's data (alpha5.yaml) as one checked, immutable record: DH table, joint limits, servo, links,
hydrodynamic coefficients, mount. Its numbers are parameters of the unit (slave.py), except the links'
cylinder segments and the jaw frame's turn, which only the data file sets."""
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from ..common.data_files import load_plain, own_file

DEFAULT_DATA = own_file(Path(__file__).parent / "alpha5.yaml")   # JSON inside an FMU
N_JOINTS = 4
N_LINKS = 5                 # link 0 (base, on the vehicle) .. link 4 (wrist and jaws)
PARENTS = (-1, 0, 1, 2, 3)  # link i's parent: joint i (1 .. 4) moves link i on link PARENTS[i]; the base none


@dataclass(frozen=True)
class ArmData:
    """The Reach Alpha 5 on its vehicle (alpha5.yaml; docs/manipulator.md). SI units, frames of the file."""

    d: np.ndarray               # (4,) m, DH d_i
    a: np.ndarray               # (4,) m, DH a_i
    alpha: np.ndarray           # (4,) rad, DH alpha_i
    offset: np.ndarray          # (4,) rad, theta_i = q_i + offset_i
    tool_offset: float          # rad, the jaw frame's turn about z_4
    q_min: np.ndarray           # (4,) rad
    q_max: np.ndarray           # (4,) rad
    rate_limit: float           # rad/s
    torque_limit: float         # N m
    position_gain: float        # 1/s
    velocity_time_constant: float   # s
    servo_substeps: int
    mass: np.ndarray            # (5,) kg
    com: np.ndarray             # (5, 3) m, in each link's frame
    volume: np.ndarray          # (5,) m^3
    cob: np.ndarray             # (5, 3) m, in each link's frame
    cyl_start: np.ndarray       # (5, 3) m
    cyl_end: np.ndarray         # (5, 3) m
    diameter: float             # m
    C_A: float                  # added-mass coefficient of the links (cylinders)
    C_D: float                  # drag coefficient of the links (cylinders)
    strips: int
    object_C_A: float
    object_C_D: float
    mount_r: np.ndarray         # (3,) m, FRD about O'
    mount_rpy: np.ndarray       # (3,) rad
    grasp_tolerance: float      # m
    rated_lift: float           # kg at full reach

    _SHAPES = {"d": (4,), "a": (4,), "alpha": (4,), "offset": (4,), "q_min": (4,), "q_max": (4,),
               "mass": (5,), "com": (5, 3), "volume": (5,), "cob": (5, 3), "cyl_start": (5, 3),
               "cyl_end": (5, 3), "mount_r": (3,), "mount_rpy": (3,)}
    _POSITIVE = ("rate_limit", "torque_limit", "position_gain", "velocity_time_constant", "diameter",
                 "grasp_tolerance")

    def __post_init__(self):
        for f in fields(self):
            if f.name == "servo_substeps" or f.name == "strips":
                value = int(getattr(self, f.name))
                if value < 1:
                    raise ValueError(f"ArmData.{f.name} must be a positive integer, got {value}")
                object.__setattr__(self, f.name, value)
                continue
            arr = np.array(getattr(self, f.name), dtype=float)
            shape = self._SHAPES.get(f.name, ())
            if arr.shape != shape:
                raise ValueError(f"ArmData.{f.name} must have shape {shape}, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"ArmData.{f.name} must be finite, got {arr.tolist()}")
            object.__setattr__(self, f.name, arr if shape else float(arr))
        for name in self._POSITIVE:
            if getattr(self, name) <= 0.0:
                raise ValueError(f"ArmData.{name} must be > 0, got {getattr(self, name)}")
        if np.any(self.mass <= 0.0) or np.any(self.volume < 0.0):
            raise ValueError("every link needs a mass > 0 kg and a volume >= 0 m3")
        if np.any(self.q_min >= self.q_max):
            raise ValueError(f"joint limits must satisfy q_min < q_max, got {self.q_min} and {self.q_max}")
        if np.any(np.linalg.norm(self.cyl_end - self.cyl_start, axis=1) <= 0.0):
            raise ValueError("every link's cylinder needs two distinct end points")
        for name in ("C_A", "C_D", "object_C_A", "object_C_D"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"ArmData.{name} must be >= 0, got {getattr(self, name)}")

    def with_values(self, **changes):
        return replace(self, **changes)

    @classmethod
    def from_yaml(cls, path=None):
        """Load alpha5.yaml (None) or a file of the same layout."""
        path = DEFAULT_DATA if path is None else Path(path)
        data = load_plain(path)
        try:
            dh, joints, servo, links = data["dh"], data["joints"], data["servo"], data["links"]
            hydro, obj, mount = data["hydrodynamics"], data["object"], data["mount"]
            return cls(
                d=dh["d"], a=dh["a"], alpha=dh["alpha"], offset=dh["offset"], tool_offset=dh["tool_offset"],
                q_min=joints["lower"], q_max=joints["upper"], rate_limit=joints["rate_limit"],
                torque_limit=joints["torque_limit"], position_gain=servo["position_gain"],
                velocity_time_constant=servo["velocity_time_constant"], servo_substeps=servo["substeps"],
                mass=links["mass"], com=links["com"], volume=links["volume"], cob=links["cob"],
                cyl_start=links["cylinder_start"], cyl_end=links["cylinder_end"], diameter=links["diameter"],
                C_A=hydro["added_mass_coefficient"], C_D=hydro["drag_coefficient"], strips=hydro["strips"],
                object_C_A=obj["added_mass_coefficient"], object_C_D=obj["drag_coefficient"],
                mount_r=mount["r"], mount_rpy=mount["rpy"], grasp_tolerance=data["grasp"]["tolerance"],
                rated_lift=data["rated_lift_full_reach"],
            )
        except KeyError as err:
            raise ValueError(f"{path}: missing entry {err}; see the layout of {DEFAULT_DATA}") from None
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: {err}") from None


def arm_parameters(arm):
    """The Manipulator unit's FMU parameters that come from an arm's data, by their FMI names (slave.py
    declares them with these names): mount_x .. mount_psi, the scalars, servo_substeps and strips
    (Integer: int), q_min[j], q_max[j], dh_d[j] .. dh_offset[j] (j = 1..4), link_mass[i],
    link_volume[i], link_com[i,k], link_cob[i,k] (i = 0..4, k = 1..3). The links' cylinder segments and
    the jaw frame's turn are no parameters: only the data file sets them."""
    values = {f"mount_{axis}": float(v) for axis, v in zip("xyz", arm.mount_r)}
    values.update({name: float(v) for name, v in zip(("mount_phi", "mount_theta", "mount_psi"), arm.mount_rpy)})
    for name in ("rate_limit", "torque_limit", "position_gain", "velocity_time_constant", "diameter", "C_A",
                 "C_D", "object_C_A", "object_C_D", "grasp_tolerance", "rated_lift"):
        values[name] = float(getattr(arm, name))
    values.update(servo_substeps=int(arm.servo_substeps), strips=int(arm.strips))
    for j in range(N_JOINTS):
        values[f"q_min[{j + 1}]"], values[f"q_max[{j + 1}]"] = float(arm.q_min[j]), float(arm.q_max[j])
    for field in ("d", "a", "alpha", "offset"):
        values.update({f"dh_{field}[{j + 1}]": float(getattr(arm, field)[j]) for j in range(N_JOINTS)})
    for field, name in (("mass", "link_mass"), ("volume", "link_volume")):
        values.update({f"{name}[{i}]": float(getattr(arm, field)[i]) for i in range(N_LINKS)})
    for field, name in (("com", "link_com"), ("cob", "link_cob")):
        values.update({f"{name}[{i},{k + 1}]": float(getattr(arm, field)[i, k])
                       for i in range(N_LINKS) for k in range(3)})
    return values


def load_parameters(path):
    """The Manipulator unit's parameter values (FMI names) of an arm data file in alpha5.yaml's layout,
    checked as ArmData checks it: a scenario can be given a whole arm file."""
    return arm_parameters(ArmData.from_yaml(path))
