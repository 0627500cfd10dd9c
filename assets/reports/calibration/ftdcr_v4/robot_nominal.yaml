# A robot description written by continuum-mj calibrate (continuum_mj.calibration); SI units.
name: ftdcr_v4
segment_lengths:
- 0.06
- 0.0625
- 0.064
links_per_segment:
- 10
- 10
- 10
backbone_radius: 0.0005
youngs_modulus: 50000000000.0
backbone_density: 6450.0
disk_radius: 0.0055
tendons_per_segment: 3
tendon_offset: 0.0045
disks_per_segment: null
disk_mass: 0.0016
first_tendon_angle: 0.0
segment_twist: -0.5281730553223454
servo_stiffness: 20000.0
max_tension: 100.0
marker_offset: 0.004876421376133517
tendon_travel: 0.0125
tendon_speed: null
calibrated: robot_calibrated.yaml
gravity: false
segment_stiffness: null
tendon_slack: null
tendon_play: null
servos:
- servo_3
- servo_4
- servo_9
- servo_2
- servo_5
- servo_8
- servo_1
- servo_6
- servo_7
base_rotation:
- 1.3830637765496065
- -0.7905500647861828
- -0.7461095919380655
base_position:
- -0.0005048693957615238
- -9.222193452420018e-05
- -0.002109319248229047
