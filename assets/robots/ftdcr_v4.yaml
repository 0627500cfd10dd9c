# The FTDCR v4 of OpenCR-MuJoCo (ContinuumRoboticsLab/opencr-mujoco, commit 17fff8b, MIT licence):
# its publishers' nominal build, SI units (continuum_mj.robots.description lists every key).
name: ftdcr_v4
segment_lengths: [0.060, 0.0625, 0.064]   # m, base first (186.5 mm in all)
links_per_segment: [10, 10, 10]
backbone_radius: 0.0005                   # m: a solid rod, 0.5 mm outer radius
youngs_modulus: 5.0e10                    # Pa: nominal 50 GPa
backbone_density: 6450.0                  # kg/m^3: NiTi (not given; its mass is the disks')
disk_radius: 0.0055                       # m
tendons_per_segment: 3                    # 120 degrees apart, each ending at its segment's last disk
tendon_offset: 0.0045                     # m from the backbone
disk_mass: 0.0016                         # kg per disk: with the backbone (0.9 g) about 49 g (given: ~50 g)
marker_offset: 0.008                      # m: the mocap marker beyond the tip along its axis
gravity: false                            # the published model runs without gravity
tendon_travel: 0.0125                     # m: the servos' range (the recordings pull up to 12.4 mm)
calibrated: ftdcr_v4_calibrated           # its description fitted to the motion capture (continuum-mj calibrate)
