# Would a softer PID stay calm on the identified station? (docs/identification.md, "What no
# physical parameter set meets"): the authors' PID run (authors_pid.yaml) on sawyer_identified
# with its z gains at a third and a tenth of the design rule's (on their Kc: Kp,z 0.00296,
# Ki,z 0.00988; the torque rows keep the design rule's). Their gains are not published.
kind: sweep
name: identified_pid_gains
description: >-
  The authors' PID on the identified station with softer z gains.
base: ../authors_pid.yaml
overrides:
  station: {profile: sawyer_identified}
axes:
  gains:
    third: {controller: {pi: {kp: [0.000987, 1.486, 1.486], ki: [0.00329, 3.811, 3.811]}}}
    tenth: {controller: {pi: {kp: [0.000296, 1.486, 1.486], ki: [0.000988, 3.811, 3.811]}}}
