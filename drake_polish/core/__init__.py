"""The paper's equations in plain numpy (no pydrake import), one idea per module.

    angles           the paper's Rx·Ry·Rz angles, their rates, wrapping
    dh               the paper's DH model of the Sawyer and its Jacobian
    constraints      the equality constraints and their sigma (eqs. 22-25)
    levels           the three levels' task matrices (eqs. 27-31)
    task_priority    recursive task-priority pseudoinverses (eqs. 6-7)
    switching_gains  the switching-gain laws: fixed, FSG, M1-M5 (eqs. 13-17)
    force_laws       the baselines (PI, admittance, impedance) and their design rule
    design_rules     Section 6.1's rules and frequencies
    design           Section 6.2's procedure: the proposed period and gains
    design_check     a configuration checked against Section 6's rules
    design_report    a design as YAML and as a table
    servo            the joint servo's calibration
    spectrum         the force's spectral statistics (recordings and runs alike)
    preston          removal by Preston's law on a grid
    preston_kernel   preston's patch update compiled (numba), the numpy one its reference
    tif              a pass's profile and the spacing of parallel passes that sums it flat
    path_timing      a path's speed profile
    feed_profile     a path's clock at a feed that varies along it
    dwell            dwell planning: the removal a profile along a path leaves, and
                     the bounded, smooth, rate-limited profile that matches a target
    vec3             small 3-vector helpers

Each function names the equation it implements. Units are SI throughout.
"""

from drake_polish.core.angles import (
    angular_velocity_map,
    paper_angles_from_rotation,
    rotation_from_paper_angles,
    wrap_angle,
)
from drake_polish.core.constraints import constraint_sigma, modified_constraint
from drake_polish.core.design import propose_design
from drake_polish.core.design_check import check_design
from drake_polish.core.dh import paper_robot_jacobian
from drake_polish.core.force_laws import (
    admittance_acceleration,
    design_admittance_gains,
    design_pi_gains,
    pi_acceleration,
)
from drake_polish.core.levels import (
    home_configuration_task,
    level1_matrix,
    sliding_mode_force_task,
    tracking_task,
    POSE_AXES,
)
from drake_polish.core.switching_gains import (
    GAIN_LAWS,
    SwitchingGainLaw,
    make_gain_law,
)
from drake_polish.core.task_priority import pinv_svd, prioritized_solve

__all__ = [
    "GAIN_LAWS",
    "POSE_AXES",
    "SwitchingGainLaw",
    "admittance_acceleration",
    "angular_velocity_map",
    "check_design",
    "constraint_sigma",
    "design_admittance_gains",
    "design_pi_gains",
    "home_configuration_task",
    "level1_matrix",
    "make_gain_law",
    "modified_constraint",
    "paper_angles_from_rotation",
    "paper_robot_jacobian",
    "pi_acceleration",
    "pinv_svd",
    "prioritized_solve",
    "propose_design",
    "rotation_from_paper_angles",
    "sliding_mode_force_task",
    "tracking_task",
    "wrap_angle",
]
