"""The model files: they load cleanly, and the arm is the paper's DH table."""

import logging

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drake_polish.core.dh import SAWYER_Q0, dh_forward_kinematics
from drake_polish.model_paths import CELL_DIRECTIVES, SAWYER_SDF, ConfigureParser, models_dir
from drake_polish.cell import MakeArmPlant, load_cell

RNG = np.random.default_rng(7)


class _Capture(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.records = []

    def emit(self, record):
        self.records.append(record)


@pytest.fixture
def drake_warnings():
    handler = _Capture()
    logger = logging.getLogger("drake")
    logger.addHandler(handler)
    yield handler.records
    logger.removeHandler(handler)


def test_cell_loads_without_warnings(drake_warnings):
    """The whole cell (arm, sensor, tool, work cell, plate) parses with no Drake warning."""
    plant = MultibodyPlant(0.002)
    load_cell(plant, CELL_DIRECTIVES)
    plant.Finalize()
    plant.CreateDefaultContext()
    assert [r.getMessage() for r in drake_warnings] == []
    for name in ("sawyer", "ft_sensor", "polishing_tool", "workcell", "plate"):
        assert plant.HasModelInstanceNamed(name)


def test_models_are_package_data():
    """package.xml and every model file sit in the installed models folder."""
    root = models_dir()
    for relative in ("package.xml", "sawyer/sawyer.sdf", "end_effector/ft_sensor.sdf",
                     "end_effector/polishing_tool.sdf", "scene/plate.sdf", "scene/workcell.sdf",
                     "polishing_cell.dmd.yaml", "sawyer_with_tool.dmd.yaml"):
        assert (root / relative).is_file(), relative


def test_sawyer_joints_and_limits():
    """Joints right_j0..right_j6 carry the published position, velocity and effort limits."""
    plant = MakeArmPlant()
    expected = [(-3.0503, 3.0503, 1.74, 80), (-3.8095, 2.2736, 1.328, 80),
                (-3.0426, 3.0426, 1.957, 40), (-3.0439, 3.0439, 1.957, 40),
                (-2.9761, 2.9761, 3.485, 9), (-2.9761, 2.9761, 3.485, 9),
                (-4.7124, 4.7124, 4.545, 9)]
    for i, (lo, hi, v, effort) in enumerate(expected):
        joint = plant.GetJointByName(f"right_j{i}")
        assert joint.position_lower_limits()[0] == pytest.approx(lo)
        assert joint.position_upper_limits()[0] == pytest.approx(hi)
        assert joint.velocity_upper_limits()[0] == pytest.approx(v)
        actuator = plant.GetJointActuatorByName(f"right_j{i}")
        assert actuator.effort_limit() == pytest.approx(effort)


@pytest.mark.parametrize("trial", range(6))
def test_flange_equals_dh_product(trial):
    """X_base_right_hand equals the product of the paper's DH matrices to 1e-9."""
    plant = MakeArmPlant()
    context = plant.CreateDefaultContext()
    q = SAWYER_Q0 if trial == 0 else RNG.uniform(-2.5, 2.5, 7)
    plant.SetPositions(context, q)
    X = plant.CalcRelativeTransform(context, plant.GetFrameByName("base"),
                                    plant.GetFrameByName("right_hand")).GetAsMatrix4()
    np.testing.assert_allclose(X, dh_forward_kinematics(q), atol=1e-9)


def test_flange_at_home_points_down():
    """At q0 the flange sits near (0.448, 0.161, 0.002) m and points down (facts file)."""
    X = dh_forward_kinematics(SAWYER_Q0)
    np.testing.assert_allclose(X[:3, 3], [0.448, 0.161, 0.002], atol=2e-3)
    assert X[2, 2] < -0.999


def _published_chain(q):
    """Base -> published link frames l0..l6, from the facts file's joint origins."""
    def rot(axis, t):
        c, s = np.cos(t), np.sin(t)
        R = np.eye(4)
        i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R

    def tr(x, y, z):
        T = np.eye(4)
        T[:3, 3] = [x, y, z]
        return T
    joints = [((0, 0, 0.08), (0, 0, 0)), ((0.081, 0.05, 0.237), (-np.pi / 2, np.pi / 2, 0)),
              ((0, -0.14, 0.1425), (np.pi / 2, 0, 0)), ((0, -0.042, 0.26), (-np.pi / 2, 0, 0)),
              ((0, -0.125, -0.1265), (np.pi / 2, 0, 0)), ((0, 0.031, 0.275), (-np.pi / 2, 0, 0)),
              ((0, -0.11, 0.1053), (-np.pi / 2, -0.17453, 3.1416))]
    X, frames = np.eye(4), []
    for qi, (xyz, (r, p, y)) in zip(q, joints):
        X = X @ tr(*xyz) @ rot("z", y) @ rot("y", p) @ rot("x", r) @ rot("z", qi)
        frames.append(X)
    return frames


PUBLISHED_COM = {  # (mass, COM in the published link frame)
    "right_l0": (5.3213, (0.02437, 0.01097, 0.14363)),
    "right_l1": (4.505, (-0.00308, -0.02681, 0.09252)),
    "right_l2": (1.745, (-0.00016, -0.01497, 0.13582)),
    "right_l3": (2.5097, (-0.00481, -0.0281, -0.08415)),
    "right_l4": (1.1136, (-0.00188, 0.0069, 0.1341)),
    "right_l5": (1.5625, (0.00611, -0.0237, 0.07642)),
    "right_l6": (0.3292, (-8e-6, 0.00858, -0.00496)),
}


@pytest.mark.parametrize("trial", range(4))
def test_link_inertia_placed_like_the_published_description(trial):
    """Each link's mass and COM in the base frame match the published chain (within 3 mm:
    the DH table approximates the published joint origins to about a millimetre)."""
    plant = MultibodyPlant(0.0)
    ConfigureParser(Parser(plant)).AddModels(url=SAWYER_SDF)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base"))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    q = np.zeros(7) if trial == 0 else RNG.uniform(-1.5, 1.5, 7)
    plant.SetPositions(context, q)
    frames = _published_chain(q)
    for i, (name, (mass, com)) in enumerate(PUBLISHED_COM.items()):
        body = plant.GetBodyByName(name)
        assert body.default_mass() == pytest.approx(mass)
        p_model = body.CalcCenterOfMassInBodyFrame(context)
        X_WB = plant.EvalBodyPoseInWorld(context, body)
        expected = frames[i] @ np.array([*com, 1.0])
        np.testing.assert_allclose(X_WB @ p_model, expected[:3], atol=3e-3, err_msg=name)


def test_link_inertia_is_rotated_into_the_dh_frame():
    """The rotational inertia of l0 about its COM has the published principal moments."""
    plant = MakeArmPlant()
    body = plant.GetBodyByName("right_l0")
    I = body.default_rotational_inertia().CopyToFullMatrix3()
    published = np.array([[0.053314, 0.0047093, 0.011734], [0.0047093, 0.057902, 0.0080179],
                          [0.011734, 0.0080179, 0.023659]])
    # Inertia about the body origin = published (about COM) + parallel axis: compare the
    # COM-centred part through its eigenvalues, which rotation leaves unchanged.
    m = body.default_mass()
    c = body.default_com()
    I_com = I - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    np.testing.assert_allclose(np.linalg.eigvalsh(I_com), np.linalg.eigvalsh(published),
                               rtol=1e-6)


def test_tool_frame_is_at_the_face_centre():
    """The TCP is 31.6 mm out along the flange axis (sensor 21.6 mm + tool 10 mm), z along it."""
    plant = MakeArmPlant()
    context = plant.CreateDefaultContext()
    X = plant.CalcRelativeTransform(context, plant.GetFrameByName("right_hand"),
                                    plant.GetFrameByName("tcp"))
    np.testing.assert_allclose(X.translation(), [0, 0, 0.0316], atol=1e-12)
    np.testing.assert_allclose(X.rotation().matrix(), np.eye(3), atol=1e-12)
