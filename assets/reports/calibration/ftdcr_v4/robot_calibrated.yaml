# A robot description written by continuum-mj calibrate (continuum_mj.calibration); SI units.
name: ftdcr_v4_calibrated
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
tendon_offset: 0.00453166474232654
disks_per_segment: 5
disk_mass: 0.0016
first_tendon_angle: 0.0
segment_twist: -0.4776809513029815
servo_stiffness: 20000.0
max_tension: 100.0
marker_offset: 0.005936301515067651
tendon_travel: 0.0125
tendon_speed: null
calibrated: null
gravity: false
segment_stiffness:
- 0.006563337848704652
- 0.006274524958893417
- 0.007799522307129014
tendon_slack:
- -3.928228366090549e-05
- -0.00010035634558146018
- 0.0002152115720109132
- -0.00013505577994500157
- 1.5586167463394422e-05
- -0.0001437068285706463
- -0.000513362517581255
- -6.877045866331075e-05
- -0.00027011668294904924
tendon_play:
- 2.4238066910219397e-05
- 2.4238066910219397e-05
- 2.4238066910219397e-05
- 6.481172045878245e-05
- 6.481172045878245e-05
- 6.481172045878245e-05
- 5.776022836025791e-05
- 5.776022836025791e-05
- 5.776022836025791e-05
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
- 1.4166884187897506
- -0.7490089507766328
- -0.6897158540264838
base_position:
- 0.0006644428691978039
- 0.0006405634074061846
- -0.004471807592695248
