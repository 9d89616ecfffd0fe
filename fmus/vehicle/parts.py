"""A vehicle built from parts: one rigid body plus point masses and buoyant volumes, lumped into the single
rigid body of eqs (6) and (12) (m, r_G, V, r_B, I_O about O'). Plain numpy; docs/vehicle.md, "Parts".

A data file (bluerov2_heavy.yaml, hinsdale_bluerov2.yaml) gives them under `parts:`

    parts:
      frame: FRD                  # or FLU (x forward, y left, z up): positions become (x, -y, -z)
      rigid_body: {name, mass | weight, volume | buoyancy, r_G, r_B, inertia: {about: G | O, Ix .. Iyz}}
      point_masses: [{name, mass | weight, volume | buoyancy (optional), position}, ...]
      buoyant_volumes: [{name, volume | buoyancy, mass | weight (optional), position}, ...]

and a part known by what it weighs in water gives `water_weight` (N, weight minus buoyancy; a buoyant
volume may give `net_buoyancy` = -water_weight) with one of `density`, `mass` or `volume` to split it.
Forces are converted with the file's environment (mass = weight / g, volume = buoyancy / (rho g)).
Every quantity is SI, about O', body frame FRD, once `frame` is applied.

`load_parameters(path)` gives the vehicle unit's parameter values (FMI names) of such a file: the loader
the master uses for a scenario unit's `data: FILE` (cosim/catalog.py).
"""
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..common.yaml_lines import key_line

FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])      # a rotation by pi about x: FLU <-> FRD
INERTIA_KEYS = ("Ix", "Iy", "Iz", "Ixy", "Ixz", "Iyz")


class DataFileError(ValueError):
    """A mistake in a vehicle data file, at `where` ('file:line: key.path')."""

    def __init__(self, message, where):
        super().__init__(f"{where}: {message}")
        self.message, self.where = message, where


@dataclass(frozen=True)
class Part:
    """One part about O' (FRD): mass m at its centre of gravity r_G, volume V centred at r_B, and its own
    inertia I_G about r_G (zero for a point)."""

    name: str
    kind: str            # rigid body, point mass, buoyant volume
    m: float             # kg
    r_G: np.ndarray      # (3,) m
    V: float             # m^3
    r_B: np.ndarray      # (3,) m
    I_G: np.ndarray      # (3, 3) kg m^2 about r_G


@dataclass(frozen=True)
class Lumped:
    """The parts as one rigid body about O' (eq 6, 12): what the vehicle model takes."""

    m: float             # kg
    r_G: np.ndarray      # (3,) m
    V: float             # m^3
    W: float             # N, weight m g
    W_w: float           # N, buoyancy rho g V
    r_B: np.ndarray      # (3,) m
    I_O: np.ndarray      # (3, 3) kg m^2 about O' (eq 6 layout: products with -)
    parts: tuple         # the Parts


# --- the lumped quantities, one function each ------------------------------------------------------------

def total_mass(parts):
    """m = sum_i m_i."""
    return float(sum(p.m for p in parts))


def centre_of_gravity(parts):
    """r_G = sum_i m_i r_G,i / m."""
    return sum(p.m * p.r_G for p in parts) / total_mass(parts)


def total_volume(parts):
    """V = sum_i V_i."""
    return float(sum(p.V for p in parts))


def buoyancy(V, rho, g):
    """W_w = rho g V (N)."""
    return rho * g * V


def weight(m, g):
    """W = m g (N)."""
    return m * g


def centre_of_buoyancy(parts):
    """r_B = sum_i V_i r_B,i / V (the centre of the displaced volume)."""
    return sum(p.V * p.r_B for p in parts) / total_volume(parts)


def point_inertia(m, r):
    """The inertia about O' of a point mass m at r (parallel-axis theorem): m (|r|^2 I - r r^T)."""
    r = np.asarray(r, dtype=float)
    return m * (r @ r * np.eye(3) - np.outer(r, r))


def inertia_about_O(parts):
    """I_O = sum_i [I_G,i + m_i (|r_G,i|^2 I - r_G,i r_G,i^T)]: each part's own inertia moved from its
    centre of gravity to O' by the parallel-axis theorem."""
    return sum(p.I_G + point_inertia(p.m, p.r_G) for p in parts)


def inertia_tensor(Ix, Iy, Iz, Ixy=0.0, Ixz=0.0, Iyz=0.0):
    """The tensor of eq (6) from moments and products (I_xy = integral of x y dm; products enter with -)."""
    return np.array([[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]], dtype=float)


def lump(parts, rho, g):
    """The parts as one rigid body about O' (Lumped)."""
    parts = tuple(parts)
    m, V = total_mass(parts), total_volume(parts)
    if m <= 0.0 or V <= 0.0:
        raise ValueError(f"the parts need a total mass > 0 and a total volume > 0, got {m} kg and {V} m3")
    I = inertia_about_O(parts)          # rebuilt from its moments and products: a zero product is eq 6's -0.0
    I_O = inertia_tensor(I[0, 0], I[1, 1], I[2, 2], 0.0 - I[0, 1], 0.0 - I[0, 2], 0.0 - I[1, 2])
    return Lumped(m=m, r_G=centre_of_gravity(parts), V=V, W=weight(m, g), W_w=buoyancy(V, rho, g),
                  r_B=centre_of_buoyancy(parts), I_O=I_O, parts=parts)


# --- reading the `parts:` section ----------------------------------------------------------------------

def read_yaml(path):
    """(plain data, tree) of a data file; a syntax error is a DataFileError at its line. A YAML file is read
    with ruamel.yaml's round-trip loader (imported only then), whose tree knows each key's line; a .json
    file (a data file's twin inside an FMU, fmus/common/data_files.py) is its own tree, without lines."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DataFileError(f"cannot read the data file: {exc.strerror}", str(path)) from None
    if path.suffix == ".json":
        tree = json.loads(text)
    else:
        from ruamel.yaml import YAML
        from ruamel.yaml.error import YAMLError
        try:
            tree = YAML(typ="rt", pure=True).load(text)
        except YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
            raise DataFileError(f"YAML error: {getattr(exc, 'problem', None) or exc}", where) from None
    if not isinstance(tree, dict):
        raise DataFileError("a vehicle data file is a YAML mapping (environment, parts or rigid_body, ...)",
                            str(path))
    return _plain(tree), tree


def _plain(node):
    if isinstance(node, dict):
        return {str(k): _plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_plain(v) for v in node]
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, (int, float)):
        return float(node) if isinstance(node, float) else int(node)
    return str(node) if isinstance(node, str) else node


def where(path, tree, keys):
    """'file:line: key.path' of the deepest key of `keys` found in the round-trip tree."""
    line = key_line(tree, keys)
    dotted = ".".join(str(k) for k in keys)
    return f"{path}:{line}: {dotted}" if line is not None else f"{path}: {dotted}"


class _Reader:
    """Reads one file's `parts:` section, every mistake a DataFileError at its line."""

    def __init__(self, path, tree, rho, g):
        self.path, self.tree, self.rho, self.g = path, tree, rho, g

    def fail(self, keys, message):
        raise DataFileError(message, where(self.path, self.tree, keys))

    def number(self, entry, keys, key):
        value = entry[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            self.fail(keys + (key,), f"must be a finite number, got {value!r}")
        return float(value)

    def vector(self, entry, keys, key, frame):
        value = entry.get(key)
        if (not isinstance(value, list) or len(value) != 3 or
                any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            self.fail(keys + (key,), f"must be a list of 3 numbers (m, {frame}), got {value!r}")
        r = np.array(value, dtype=float)
        if not np.all(np.isfinite(r)):
            self.fail(keys + (key,), f"must be finite, got {value!r}")
        return FLU_TO_FRD @ r if frame == "FLU" else r

    def one_of(self, entry, keys, names, what, required):
        given = [n for n in names if n in entry]
        if len(given) > 1:
            self.fail(keys + (given[1],), f"give the {what} once: one of {', '.join(names)}")
        if not given:
            if required:
                self.fail(keys, f"needs the {what}: one of {', '.join(names)}")
            return None
        return given[0]

    def mass_and_volume(self, entry, keys, kind):
        """(m, V) of a part: mass | weight, volume | buoyancy, or water_weight / net_buoyancy split by
        density, mass or volume."""
        g, rho = self.g, self.rho
        net_key = self.one_of(entry, keys, ("water_weight", "net_buoyancy"), "weight in water", False)
        m_key = self.one_of(entry, keys, ("mass", "weight"), "mass", False)
        V_key = self.one_of(entry, keys, ("volume", "buoyancy"), "volume", False)
        m = None if m_key is None else self.number(entry, keys, m_key) / (g if m_key == "weight" else 1.0)
        V = None if V_key is None else self.number(entry, keys, V_key) / (rho * g if V_key == "buoyancy" else 1.0)
        if net_key is not None:
            net = self.number(entry, keys, net_key) * (1.0 if net_key == "water_weight" else -1.0)  # N, down
            if "density" in entry:
                if m is not None or V is not None:
                    self.fail(keys + ("density",), f"give `{net_key}` with one of density, mass or volume")
                density = self.number(entry, keys, "density")
                if density <= 0.0 or density == rho:
                    self.fail(keys + ("density",), f"must be > 0 and differ from the water's ({rho} kg/m3)")
                m = net / (g * (1.0 - rho / density))           # m g - rho g m / density = net
                V = m / density
            elif m is not None and V is None:
                V = (m * g - net) / (rho * g)
            elif V is not None and m is None:
                m = net / g + rho * V
            else:
                self.fail(keys + (net_key,), f"`{net_key}` needs exactly one of density, mass or volume to "
                          "split it into mass and volume")
        elif "density" in entry:
            if (m is None) == (V is None):
                self.fail(keys + ("density",), "density completes a mass or a volume given alone")
            density = self.number(entry, keys, "density")
            if density <= 0.0:
                self.fail(keys + ("density",), "must be > 0")
            m, V = (V * density, V) if m is None else (m, m / density)
        if kind == "point mass" and m is None:
            self.fail(keys, "a point mass needs its mass (mass, weight, or water_weight with density)")
        if kind == "buoyant volume" and V is None:
            self.fail(keys, "a buoyant volume needs its volume (volume, buoyancy, or net_buoyancy with density)")
        m, V = m or 0.0, V or 0.0
        if m < 0.0 or V < 0.0:
            self.fail(keys, f"the part's mass and volume must be >= 0, got {m} kg and {V} m3 (a weight in "
                            "water and a density that do not fit?)")
        return m, V

    def inertia(self, entry, keys, frame, m, r_G):
        """The rigid body's inertia about its centre of gravity (given about G or about O')."""
        spec = entry.get("inertia")
        keys = keys + ("inertia",)
        if not isinstance(spec, dict):
            self.fail(keys, "needs {about: G or O, Ix, Iy, Iz, Ixy, Ixz, Iyz} (kg m2; products optional)")
        unknown = set(spec) - set(INERTIA_KEYS) - {"about"}
        if unknown:
            self.fail(keys + (sorted(unknown)[0],), f"unknown key (the keys are about, {', '.join(INERTIA_KEYS)})")
        about = spec.get("about")
        if about not in ("G", "O"):
            self.fail(keys + ("about",), f"must be G (the part's centre of gravity) or O (O'), got {about!r}")
        for key in INERTIA_KEYS[:3]:
            if key not in spec:
                self.fail(keys, f"needs {key}")
        I = inertia_tensor(*(self.number(spec, keys, k) if k in spec else 0.0 for k in INERTIA_KEYS))
        if frame == "FLU":
            I = FLU_TO_FRD @ I @ FLU_TO_FRD
        if about == "O":
            I = I - point_inertia(m, r_G)
        if np.any(np.linalg.eigvalsh(I) < -1e-12):
            self.fail(keys, f"the inertia about the centre of gravity is not positive semi-definite:\n{I}")
        return I

    def parts(self, section):
        keys = ("parts",)
        if not isinstance(section, dict):
            self.fail(keys, "must be a mapping: frame, rigid_body, point_masses, buoyant_volumes")
        unknown = set(section) - {"frame", "rigid_body", "point_masses", "buoyant_volumes"}
        if unknown:
            self.fail(keys + (sorted(unknown)[0],), "unknown key (the keys are frame, rigid_body, point_masses, "
                                                    "buoyant_volumes)")
        frame = section.get("frame", "FRD")
        if frame not in ("FRD", "FLU"):
            self.fail(keys + ("frame",), f"must be FRD or FLU, got {frame!r}")
        if "rigid_body" not in section:
            self.fail(keys, "needs the rigid_body")
        out = [self.rigid_body(section["rigid_body"], keys + ("rigid_body",), frame)]
        for group, kind in (("point_masses", "point mass"), ("buoyant_volumes", "buoyant volume")):
            entries = section.get(group, [])
            if not isinstance(entries, list):
                self.fail(keys + (group,), "must be a list of parts")
            for index, entry in enumerate(entries):
                out.append(self.point(entry, keys + (group, index), frame, kind))
        names = [p.name for p in out]
        for index, name in enumerate(names):
            if names.index(name) != index:
                self.fail(keys, f"two parts are named {name!r}")
        return out

    def _check_keys(self, entry, keys, allowed):
        if not isinstance(entry, dict):
            self.fail(keys, "must be a mapping")
        unknown = set(entry) - set(allowed)
        if unknown:
            self.fail(keys + (sorted(unknown)[0],), f"unknown key (the keys are {', '.join(allowed)})")

    _MASS_KEYS = ("mass", "weight", "volume", "buoyancy", "water_weight", "net_buoyancy", "density")

    def rigid_body(self, entry, keys, frame):
        self._check_keys(entry, keys, ("name", "r_G", "r_B", "inertia") + self._MASS_KEYS)
        m, V = self.mass_and_volume(entry, keys, "point mass")
        if m <= 0.0:
            self.fail(keys, "the rigid body needs a mass > 0")
        r_G = self.vector(entry, keys, "r_G", frame)
        r_B = self.vector(entry, keys, "r_B", frame) if V > 0.0 or "r_B" in entry else r_G
        return Part(str(entry.get("name", "rigid body")), "rigid body", m, r_G, V, r_B,
                    self.inertia(entry, keys, frame, m, r_G))

    def point(self, entry, keys, frame, kind):
        self._check_keys(entry, keys, ("name", "position") + self._MASS_KEYS)
        if "name" not in entry:
            self.fail(keys, f"a {kind} needs a name")
        m, V = self.mass_and_volume(entry, keys, kind)
        r = self.vector(entry, keys, "position", frame)
        return Part(str(entry["name"]), kind, m, r, V, r, np.zeros((3, 3)))


def parts_of(data, tree, path):
    """The Parts of a data file's `parts:` section (its environment's rho and g convert forces)."""
    env = data.get("environment", {})
    try:
        rho, g = float(env["rho"]), float(env["g"])
    except (KeyError, TypeError, ValueError):
        raise DataFileError("needs environment: {rho: kg/m3, g: m/s2} (forces are converted with them)",
                            where(path, tree, ("environment",))) from None
    return _Reader(path, tree, rho, g).parts(data["parts"])


def lumped_of(path):
    """The Lumped vehicle of a data file with a `parts:` section."""
    data, tree = read_yaml(path)
    if "parts" not in data:
        raise DataFileError("has no `parts:` section (a vehicle given as one rigid_body)", str(path))
    env = data["environment"]
    return lump(parts_of(data, tree, path), float(env["rho"]), float(env["g"]))


# --- the vehicle unit's parameters ---------------------------------------------------------------------

def parameter_values(p):
    """{FMI parameter name: value} of the vehicle unit (fmus/vehicle/slave.py) for VehicleParameters p: the
    names `python -m cosim info vehicle_no_arm --parameters` lists for the data file's numbers."""
    values = {"m": p.m}
    values.update({f"{a}_G": v for a, v in zip("xyz", p.r_G)})
    values.update({f"{a}_B": v for a, v in zip("xyz", p.r_B)})
    I = p.I_O
    values.update(zip(("I_x", "I_y", "I_z", "I_xy", "I_xz", "I_yz"),
                      (I[0, 0], I[1, 1], I[2, 2], -I[0, 1], -I[0, 2], -I[1, 2])))
    values.update(V=p.V, rho=p.rho, g=p.g)
    for name, matrix in (("M_a", p.M_a), ("D_l", p.D_l)):
        values.update({f"{name}[{i + 1},{j + 1}]": matrix[i, j] for i in range(6) for j in range(6)})
    values.update({f"D_q[{k + 1},{i + 1},{j + 1}]": p.D_q[k, i, j]
                   for k in range(6) for i in range(6) for j in range(6)})
    values.update({f"{a}_p": v for a, v in zip("xyz", p.r_p)})
    values["rho_p"] = p.rho_p
    return {name: float(value) for name, value in values.items()}


def load_parameters(path):
    """{FMI parameter name: value} of the vehicle data file at `path` (parts or one rigid body); a mistake
    is a DataFileError (a ValueError) naming the file and, where it can, the line."""
    from .parameters import VehicleParameters

    return parameter_values(VehicleParameters.from_yaml(path))


def describe(path):
    """The lines `python -m cosim info` prints of a vehicle data file: its parts and their lumped body."""
    from .parameters import VehicleParameters, with_payload

    p = VehicleParameters.from_yaml(path)
    data, tree = read_yaml(path)
    parts = parts_of(data, tree, path) if "parts" in data else ()
    props = with_payload(p, 0.0)
    vec = lambda a: "[" + ", ".join(f"{v:+.6f}" for v in a) + "]"        # noqa: E731
    lines = [f"vehicle data {path}" + ("" if parts else " (one rigid body, no parts)"), "  lumped about O' (FRD):",
             f"    m   {p.m:.6f} kg        r_G {vec(p.r_G)} m",
             f"    V   {p.V:.9f} m3   r_B {vec(p.r_B)} m",
             f"    W   {props.W:.4f} N   W_w (rho g V) {props.W_w:.4f} N   W - W_w {props.W - props.W_w:+.4f} N"
             f"   (rho {p.rho:g} kg/m3, g {p.g:g} m/s2)",
             "    I_O " + "  ".join(vec(row) for row in p.I_O) + " kg m2"]
    if parts:
        lines.append(f"  parts ({len(parts)}):")
        lines.append(f"    {'name':34s} {'kind':15s} {'m kg':>9s} {'V m3':>11s} {'in water N':>11s}  r_G (= r_B for a point), m")
        for part in parts:
            net = part.m * p.g - p.rho * p.g * part.V
            lines.append(f"    {part.name[:34]:34s} {part.kind:15s} {part.m:9.4f} {part.V:11.4e} {net:+11.4f}  "
                         f"{vec(part.r_G)}" + ("" if part.kind != "rigid body" else f" B {vec(part.r_B)}"))
    return lines
