"""Drake systems of drake_polish: one LeafSystem per module, thin wrappers over core/."""

from drake_polish.core.switching_gains import SwitchingGainConfig
from drake_polish.systems.admittance_force_task import (AdmittanceForceTask,
                                                        AdmittanceForceTaskConfig)
from drake_polish.systems.force_filter import ForceSensorFilter, ForceSensorFilterConfig
from drake_polish.systems.force_task import ForceTaskBase
from drake_polish.systems.ft_sensor import ForceTorqueSensor, ForceTorqueSensorConfig
from drake_polish.systems.ground_truth import GroundTruth, GroundTruthView
from drake_polish.systems.home_task import HomeConfigurationTask, HomeConfigurationTaskConfig
from drake_polish.systems.kinematics import ToolKinematics, paper_pose_and_jacobians
from drake_polish.systems.pi_force_task import PIForceTask, PIForceTaskConfig
from drake_polish.systems.plate_support import (PlateSupport, PlateSupportConfig,
                                                SupportKeyframe, SupportState)
from drake_polish.systems.reference import ReferencePath, ReferencePathConfig
from drake_polish.systems.sliding_mode_task import SlidingModeForceTask, SlidingModeForceTaskConfig
from drake_polish.systems.sensor_faults import FaultsConfig, SensorFaults
from drake_polish.systems.supervisor import (AbortReason, Supervisor, SupervisorConfig,
                                             SupervisorStatus)
from drake_polish.systems.switching_gain_adapter import SwitchingGainAdapter
from drake_polish.systems.task_priority_solver import TaskPrioritySolver
from drake_polish.systems.timing import TickTimer
from drake_polish.systems.tracking_task import TrackingTask, TrackingTaskConfig
from drake_polish.systems.velocity_integrator import VelocityCommandIntegrator

__all__ = [
    "AdmittanceForceTask", "AdmittanceForceTaskConfig",
    "ForceTaskBase",
    "PIForceTask", "PIForceTaskConfig",
    "ForceSensorFilter", "ForceSensorFilterConfig",
    "ForceTorqueSensor", "ForceTorqueSensorConfig",
    "GroundTruth", "GroundTruthView",
    "HomeConfigurationTask", "HomeConfigurationTaskConfig",
    "PlateSupport", "PlateSupportConfig", "SupportKeyframe", "SupportState",
    "ReferencePath", "ReferencePathConfig",
    "SlidingModeForceTask", "SlidingModeForceTaskConfig",
    "SensorFaults", "FaultsConfig",
    "Supervisor", "SupervisorConfig", "SupervisorStatus", "AbortReason",
    "SwitchingGainAdapter", "SwitchingGainConfig",
    "TaskPrioritySolver",
    "TickTimer",
    "ToolKinematics", "paper_pose_and_jacobians",
    "TrackingTask", "TrackingTaskConfig",
    "VelocityCommandIntegrator",
]
