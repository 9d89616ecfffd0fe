"""A vehicle built from parts (fmus/vehicle/parts.py): the lumping formulas, the shipped files in parts form,
the Hinsdale vehicle and the data loader's parameter names."""
from pathlib import Path

import numpy as np
import pytest

from fmus.vehicle import parts
from fmus.vehicle.equations import inertia_matrix
from fmus.vehicle.parameters import DEFAULT_DATA, VehicleParameters

HERE = DEFAULT_DATA.parent
OLD = {   # the single rigid bodies of the two default files before they were given as parts
    "bluerov2_heavy.yaml": dict(m=15.257, V=0.015359, r_G=[0.0313, 0.0, 0.0087], r_B=[0.0311, 0.0, -0.0140],
                                I=dict(Ix=0.2956, Iy=0.3971, Iz=0.5015, Ixy=0.0, Ixz=0.0422, Iyz=0.0)),
    "bluerov2_heavy_no_arm.yaml": dict(m=13.985064, V=0.014785897, r_G=[0.00872289, 0.0, -0.00416213],
                                       r_B=[0.0235727, 0.0, -0.02031041],
                                       I=dict(Ix=0.26698492, Iy=0.26766462, Iz=0.40067970, Ixy=0.0,
                                              Ixz=-0.01463883, Iyz=0.0)),
}


@pytest.mark.parametrize("name", sorted(OLD))
def test_the_default_files_lump_to_their_earlier_single_body(name):
    p, old = VehicleParameters.from_yaml(HERE / name), OLD[name]
    assert p.m == pytest.approx(old["m"], rel=1e-12)
    assert p.V == pytest.approx(old["V"], rel=1e-12)
    np.testing.assert_allclose(p.r_G, old["r_G"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(p.r_B, old["r_B"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(p.I_O, inertia_matrix(**old["I"]), rtol=1e-9, atol=1e-15)


def test_point_masses_add_by_the_parallel_axis_theorem():
    body = parts.Part("b", "rigid body", 10.0, np.zeros(3), 0.01, np.array([0, 0, -0.01]), np.diag([1.0, 2.0, 3.0]))
    r = np.array([0.3, -0.1, 0.2])
    point = parts.Part("p", "point mass", 2.0, r, 0.001, r, np.zeros((3, 3)))
    L = parts.lump([body, point], rho=1000.0, g=9.81)
    assert L.m == 12.0 and L.V == pytest.approx(0.011)
    np.testing.assert_allclose(L.r_G, 2.0 * r / 12.0)
    np.testing.assert_allclose(L.r_B, (0.01 * np.array([0, 0, -0.01]) + 0.001 * r) / 0.011)
    np.testing.assert_allclose(L.I_O, np.diag([1.0, 2.0, 3.0]) + 2.0 * (r @ r * np.eye(3) - np.outer(r, r)))
    assert L.W_w == pytest.approx(1000.0 * 9.81 * 0.011) and L.W == pytest.approx(12.0 * 9.81)


def _write(tmp_path, parts_text):
    text = (HERE / "hinsdale_bluerov2.yaml").read_text()
    start, end = text.index("\nparts:") + 1, text.index("\nadded_mass:") + 1
    path = tmp_path / "v.yaml"
    path.write_text(text[:start] + parts_text + text[end:])
    return path


def test_a_weight_in_water_keeps_its_net_force_whatever_the_density(tmp_path):
    base = ("parts:\n  frame: FLU\n  rigid_body: {mass: 10.0, volume: 0.01, r_G: [0, 0, 0], r_B: [0, 0, 0.02],\n"
            "    inertia: {about: O, Ix: 0.2, Iy: 0.3, Iz: 0.4}}\n"
            "  point_masses:\n    - {name: w, water_weight: 3.0, density: DENSITY, position: [0.1, 0.2, 0.3]}\n")
    results = [parts.lumped_of(_write(tmp_path, base.replace("DENSITY", d))) for d in ("11340.0", "2000.0")]
    for L in results:
        w = L.parts[1]
        assert w.m * 9.81 - 997.0 * 9.81 * w.V == pytest.approx(3.0)
        np.testing.assert_allclose(w.r_G, [0.1, -0.2, -0.3])              # FLU -> FRD
        assert L.r_B[2] == pytest.approx((0.01 * -0.02 + w.V * -0.3) / L.V)
    moments = [L.W * L.r_G - L.W_w * L.r_B for L in results]            # the restoring moment arm: the same
    np.testing.assert_allclose(moments[0], moments[1], atol=1e-12)
    np.testing.assert_allclose(results[0].I_O[:1, :1], [[0.2 + results[0].parts[1].m * (0.2 ** 2 + 0.3 ** 2)]])


def test_mistakes_in_the_parts_name_their_line(tmp_path):
    bad = ("parts:\n  rigid_body: {mass: 10.0, volume: 0.01, r_G: [0, 0, 0], r_B: [0, 0, 0],\n"
           "    inertia: {about: G, Ix: 0.2, Iy: 0.3, Iz: 0.4}}\n  point_masses:\n"
           "    - {name: w, water_weight: 3.0, position: [0.1, 0.2, 0.3]}\n")
    path = _write(tmp_path, bad)
    with pytest.raises(parts.DataFileError) as err:
        VehicleParameters.from_yaml(path)
    line = path.read_text().splitlines().index("    - {name: w, water_weight: 3.0, position: [0.1, 0.2, 0.3]}") + 1
    assert err.value.where.startswith(f"{path}:{line}: parts.point_masses.0") and "density" in err.value.message


def test_the_hinsdale_vehicle():
    p = VehicleParameters.from_yaml(HERE / "hinsdale_bluerov2.yaml")
    L = parts.lumped_of(HERE / "hinsdale_bluerov2.yaml")
    assert p.rho == 997.0 and p.g == 9.81
    vehicle = L.parts[0]
    assert vehicle.m == 13.17 and vehicle.V * 997.0 * 9.81 == pytest.approx(13.082 * 9.81)
    np.testing.assert_allclose(vehicle.r_B, [0.0074, 0.0, -0.02])          # their FLU [0.0074, 0, 0.02]
    net = {q.name: q.m * 9.81 - 997.0 * 9.81 * q.V for q in L.parts[1:]}
    assert net == pytest.approx({"weightCA": 3.24, "weightBL": 1.62, "weightBR": 1.62, "dvl": 0.69,
                                 "dvlbracket": 1.01, "foamL": -8.46, "foamR": -8.86})
    assert L.W - L.W_w == pytest.approx((13.17 - 13.082) * 9.81 + 3.24 + 3.24 + 0.69 + 1.01 - 17.32)
    np.testing.assert_array_equal(np.diag(p.D_l), [4.03, 6.22, 5.18, 0.07, 0.07, 0.07])   # linear first, as named
    np.testing.assert_array_equal([p.D_q[i, i, i] for i in range(6)], [18.18, 21.66, 36.99, 1.55, 1.55, 1.55])
    np.testing.assert_array_equal(np.diag(p.M_a), [5.5, 12.7, 14.57, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("name", ["bluerov2_heavy_no_arm.yaml", "hinsdale_bluerov2.yaml"])
def test_load_parameters_gives_the_units_parameter_names(name):
    values = parts.load_parameters(HERE / name)
    from fmus.vehicle.slave import VehicleNoArm
    slave = VehicleNoArm(instance_name="v", resources=str(Path.cwd()), visible=False)
    names = {v.name for v in slave.vars.values()}
    assert set(values) <= names
    if name == "bluerov2_heavy_no_arm.yaml":
        assert all(values[n] == slave.par[n] for n in values)
    assert len(values) == 1 + 3 + 3 + 6 + 3 + 36 + 36 + 216 + 3 + 1
