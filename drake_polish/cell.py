"""The polishing cell's models and the facts about them that more than one layer needs.

The arm with its sensor and tool (`MakeArmPlant`: the controller's kinematics model), its
joints and limits, the frames the controller works in (TCP, base), and the cell's layout
(where the plate rests on the table) that the station and the start check both use. Below
the station, the start check and the controller; it imports none of them.
"""

import functools
from typing import Optional

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import MultibodyPlant

from drake_polish.model_paths import ARM_DIRECTIVES, CELL_DIRECTIVES, ConfigureParser

ARM_MODEL = "sawyer"
TOOL_MODEL = "polishing_tool"
PLATE_MODEL = "plate"
TCP_FRAME = "tcp"
BASE_FRAME = "base"
PLATE_THICKNESS = 0.003
PLATE_CONTACT_DEPTH = 0.02  # the plate's compliant collision box (models/scene/plate.sdf)
TOOL_FACE_SIDE = 0.043  # the tool's square face (m), models/end_effector/polishing_tool.sdf


def load_cell(plant: MultibodyPlant, directives: str = CELL_DIRECTIVES,
              plate_file: Optional[str] = None, plate_height: Optional[float] = None):
    """Adds the models of `directives` (a package:// URL) to `plant`; `plate_file` (a file
    URI or path) replaces the flat plate's model, its frame `plate_height` above the seat."""
    parser = ConfigureParser(Parser(plant))
    path = parser.package_map().ResolveUrl(directives)
    loaded = LoadModelDirectives(path)
    if plate_file is not None:
        for directive in loaded.directives:
            if directive.add_model and directive.add_model.name == PLATE_MODEL:
                directive.add_model.file = str(plate_file)
                if plate_height is not None:
                    pose = directive.add_model.default_free_body_pose[PLATE_MODEL]
                    pose.translation = [0.0, 0.0, float(plate_height)]
    return ProcessModelDirectives(loaded, parser)


def MakeArmPlant(time_step: float = 0.0) -> MultibodyPlant:
    """The arm with sensor and tool, its base welded to the world: the controller's model."""
    plant = MultibodyPlant(time_step)
    load_cell(plant, ARM_DIRECTIVES)
    plant.Finalize()
    return plant


def arm_joints(plant: MultibodyPlant):
    """The arm's actuated joints in actuator order (Sawyer: right_j0 ... right_j6): the one
    place that knows which joints the controller commands. `plant` must be finalized."""
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    return [plant.get_joint_actuator(a).joint() for a in plant.GetJointActuatorIndices(arm)]


@functools.lru_cache(maxsize=1)
def arm_joint_count() -> int:
    """The number of joints the controller commands (7 for Sawyer), from the arm model."""
    return len(arm_joints(MakeArmPlant()))


def arm_limits(plant: MultibodyPlant):
    """(q_lower, q_upper, v_limit) of the arm's joints (rad, rad/s), from the model."""
    joints = arm_joints(plant)
    return (np.array([j.position_lower_limits()[0] for j in joints]),
            np.array([j.position_upper_limits()[0] for j in joints]),
            np.array([j.velocity_upper_limits()[0] for j in joints]))


def plate_rest_pose(plant: MultibodyPlant, height: float = PLATE_THICKNESS) -> RigidTransform:
    """X_W_rest: the plate body frame at rest, `height` above the table (the flat plate's
    top surface; a curved part's apex)."""
    context = plant.CreateDefaultContext()
    X_W_seat = plant.GetFrameByName("plate_seat").CalcPoseInWorld(context)
    return X_W_seat @ RigidTransform([0, 0, height])


@functools.lru_cache(maxsize=8)
def part_rest_in_base(height: float = PLATE_THICKNESS) -> RigidTransform:
    """The part's rest frame, `height` above the table, in the arm's base frame (the work
    cell's layout, built once per height)."""
    plant = MultibodyPlant(0.0)
    load_cell(plant, CELL_DIRECTIVES)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    X_WB = plant.GetFrameByName(BASE_FRAME, arm).CalcPoseInWorld(context)
    return X_WB.inverse() @ plate_rest_pose(plant, height)


def contact_stiffness(modulus=2.7e5, face_side=TOOL_FACE_SIDE,
                      half_depth=PLATE_CONTACT_DEPTH / 2):
    """Hydroelastic normal stiffness of the tool face on the plate: E·A / (d/2) (N/m), d the
    depth of the plate's compliant collision box (see models/scene/plate.sdf)."""
    return modulus * face_side ** 2 / half_depth
