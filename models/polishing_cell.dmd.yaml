# The polishing cell: work cell (pedestal + table), the Sawyer arm on its pedestal, the
# wrist F/T sensor on the flange, the tool on the sensor, and the plate lying on the table.
directives:
- add_model:
    name: workcell
    file: package://drake_polish/scene/workcell.sdf
- add_weld:
    parent: world
    child: workcell::pedestal
- add_model:
    name: sawyer
    file: package://drake_polish/sawyer/sawyer.sdf
- add_weld:
    parent: workcell::arm_mount
    child: sawyer::base
- add_model:
    name: ft_sensor
    file: package://drake_polish/end_effector/ft_sensor.sdf
- add_weld:
    parent: sawyer::right_hand
    child: ft_sensor::ft_sensor
- add_model:
    name: polishing_tool
    file: package://drake_polish/end_effector/polishing_tool.sdf
- add_weld:
    parent: ft_sensor::tool_side
    child: polishing_tool::tool
- add_model:
    name: plate
    file: package://drake_polish/scene/plate.sdf
    default_free_body_pose:
      plate:
        base_frame: workcell::plate_seat
        translation: [0, 0, 0.003]
