# The arm with its sensor and tool, welded to the world at the arm base: the model the
# controller's kinematics and the joint controller's gravity compensation use.
directives:
- add_model:
    name: sawyer
    file: package://drake_polish/sawyer/sawyer.sdf
- add_weld:
    parent: world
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
