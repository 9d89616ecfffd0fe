"""The vehicle's data: VehicleParameters read from a data file (bluerov2_heavy.yaml), and the mass
properties of vehicle plus payload (with_payload; docs/vehicle.md, "Payload")."""
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from ..common.data_files import own_file
from .equations import inertia_matrix

# the unit's own data files (their JSON twins inside an FMU: fmus/common/data_files.py)
DEFAULT_DATA = own_file(Path(__file__).parent / "bluerov2_heavy.yaml")
NO_ARM_DATA = own_file(Path(__file__).parent / "bluerov2_heavy_no_arm.yaml")

ADDED_MASS_NAMES = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
LINEAR_DAMPING_NAMES = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")
QUADRATIC_DAMPING_NAMES = ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr")


@dataclass(frozen=True)
class VehicleParameters:
    """Vehicle data about O'. m and V are the vehicle's without payload; M_a, D_l, D_q are positive."""

    m: float            # kg, vehicle without payload
    r_G: np.ndarray     # (3,) m, centre of gravity
    r_B: np.ndarray     # (3,) m, centre of buoyancy
    I_O: np.ndarray     # (3, 3) kg m^2, inertia about O' (eq 6 layout)
    V: float            # m^3, displaced volume
    rho: float          # kg/m^3, water density
    g: float            # m/s^2
    M_a: np.ndarray     # (6, 6) added mass, eq (7)
    D_l: np.ndarray     # (6, 6) linear damping, eq (10)
    D_q: np.ndarray     # (6, 6, 6) quadratic damping, eq (11)
    r_p: np.ndarray     # (3,) m, payload grip point
    rho_p: float        # kg/m^3, payload density

    _SHAPES = {"r_G": (3,), "r_B": (3,), "I_O": (3, 3), "M_a": (6, 6), "D_l": (6, 6), "D_q": (6, 6, 6),
               "r_p": (3,)}

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            shape = self._SHAPES.get(f.name, ())
            arr = np.array(value, dtype=float)
            if arr.shape != shape:
                raise ValueError(f"VehicleParameters.{f.name} must have shape {shape}, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"VehicleParameters.{f.name} must be finite, got {value}")
            object.__setattr__(self, f.name, arr if shape else float(arr))
        for name in ("m", "V", "rho", "rho_p"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"VehicleParameters.{name} must be positive, got {getattr(self, name)}")
        for name in ("I_O", "M_a"):
            mat = getattr(self, name)
            if not np.allclose(mat, mat.T, rtol=1e-9, atol=1e-12):
                raise ValueError(f"VehicleParameters.{name} must be symmetric (the kinetic energy is a "
                                 f"quadratic form), got\n{mat}")

    @classmethod
    def from_yaml(cls, path=None):
        """Load a data file in the layout of bluerov2_heavy.yaml (None: that default file)."""
        path = DEFAULT_DATA if path is None else Path(path)
        from . import parts as parts_module      # (parts.py imports this module for load_parameters)

        data, tree = parts_module.read_yaml(path)
        try:
            env, payload = data["environment"], data["payload"]
            if "parts" in data:                   # a vehicle built from parts (parts.py), lumped about O'
                if "rigid_body" in data:
                    raise parts_module.DataFileError("give `parts:` or `rigid_body:`, not both",
                                                     parts_module.where(path, tree, ("rigid_body",)))
                body = parts_module.lump(parts_module.parts_of(data, tree, path), float(env["rho"]),
                                         float(env["g"]))
                mass, r_G, r_B, I_O, V = body.m, body.r_G, body.r_B, body.I_O, body.V
            else:
                body = data["rigid_body"]
                mass, r_G, r_B, V = body["mass"], body["r_G"], body["r_B"], body["volume"]
                I_O = inertia_matrix(**body["inertia_O"])
            return cls(
                m=mass, r_G=r_G, r_B=r_B, I_O=I_O, V=V, rho=env["rho"], g=env["g"],
                M_a=_matrix_or_derivatives(data, "added_mass", ADDED_MASS_NAMES),
                D_l=_matrix_or_derivatives(data, "linear_damping", LINEAR_DAMPING_NAMES),
                D_q=_quadratic_damping(data, "quadratic_damping", QUADRATIC_DAMPING_NAMES),
                r_p=payload["grip_point"], rho_p=payload["density"],
            )
        except parts_module.DataFileError:
            raise
        except KeyError as err:
            raise ValueError(f"{path}: missing entry {err}; see the layout of {DEFAULT_DATA}") from None
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: {err}") from None


def _derivatives(data, key, names):
    """The six named Fossen derivatives of section `key`, checking that nothing else is there."""
    if set(data[key]) != set(names):
        raise ValueError(f"'{key}' must hold exactly {list(names)}, or a single full-matrix entry; "
                         f"got {sorted(data[key])}")
    return np.array([data[key][n] for n in names], dtype=float)


def _matrix_or_derivatives(data, key, names):
    """A positive 6x6 matrix: given as {matrix: 6x6}, or as -diag of the six Fossen derivatives."""
    if list(data[key]) == ["matrix"]:
        return np.array(data[key]["matrix"], dtype=float)
    return np.diag(0.0 - _derivatives(data, key, names))   # 0.0 - x: no -0.0 in the interface


def _quadratic_damping(data, key, names):
    """D_q (6, 6, 6) of eq (11): {matrices: six 6x6}, or D_q[i][i, i] = -(i-th Fossen derivative)."""
    if list(data[key]) == ["matrices"]:
        return np.array(data[key]["matrices"], dtype=float)
    out = np.zeros((6, 6, 6))
    i = np.arange(6)
    out[i, i, i] = -_derivatives(data, key, names)
    return out


@dataclass(frozen=True)
class MassProperties:
    """Mass, weight and buoyancy of vehicle plus payload, all about O'."""

    m: float            # kg
    r_G: np.ndarray     # (3,) m
    I_O: np.ndarray     # (3, 3) kg m^2
    W: float            # N, total weight
    W_w: float          # N, total buoyancy
    r_B: np.ndarray     # (3,) m, centre of the displaced volume


def with_payload(params, dm):
    """Mass properties with a point payload dm held at r_p (docs/vehicle.md, "Payload").

    m' = m + dm, r_G' = (m r_G + dm r_p)/m', I_O' = I_O + dm (|r_p|^2 I - r_p r_p^T), W = m' g; the payload
    displaces dm/rho_p at r_p, so W_w = rho g (V + dm/rho_p) and r_B moves to the volume-weighted centre.
    """
    m = params.m + dm
    r_p = params.r_p
    dV = dm / params.rho_p
    V = params.V + dV
    return MassProperties(
        m=m,
        r_G=(params.m * params.r_G + dm * r_p) / m,
        I_O=params.I_O + dm * (r_p @ r_p * np.eye(3) - np.outer(r_p, r_p)),
        W=m * params.g,
        W_w=params.rho * params.g * V,
        r_B=(params.V * params.r_B + dV * r_p) / V,
    )
