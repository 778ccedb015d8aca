"""Drake systems of drake_polish: one LeafSystem per module, thin wrappers over core/.

Import each from its module (this package imports none of them, so that a process that
runs only the controller loads only the controller's systems):

    the controller's   force_filter, sensor_faults, kinematics, force_task,
                       sliding_mode_task, switching_gain_adapter, pi_force_task,
                       admittance_force_task, reference, tracking_task, home_task,
                       task_priority_solver, velocity_integrator, supervisor, timing
    the simulator's    ft_sensor (and the sensor's stream), joint_friction (Coulomb
                       friction with stiction in the joints), plate_support (a package),
                       ground_truth, removal (Preston's law over the contact; its
                       target and dwell plan's keys in dwell_config), dc_motor,
                       motor_velocity_smc (Section 5's motor and its controller)
    shared             caching (DeclareCachedValue: a Python value computed once per
                       change of its prerequisites)
"""
