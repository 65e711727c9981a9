# GENERATED from hunting_ros/model/config/schema.py by
#   hunting params --yaml > config/wheelset.yaml
# Do not edit: change the schema (test/test_schema.py fails when they differ).
# The nominal wheelset of seed Table 2 plus the constants the paper omits, in the
# ROS 2 parameter-file shape: sim_node reads it with --ros-args --params-file, the
# CLI and the tests with hunting_ros.model.params.load_config. Run-time parameters
# (settable while the node runs) are marked [run time]; docs/PARAMETERS.md has ranges.
/**:
  ros__parameters:
    # --- model structure (read-only at run time) ---
    model: 3dof                          # equations of motion: 2dof (seed section 3), 3dof (seed section 2), bogie (two 2dof-type wheelsets in a frame, the Cooperrider bogie: docs/MODEL.md section 15), or car (a car body on two such bogies: section 17)
    contact: dcc                         # creep coefficients: scc (seed Table 2) or dcc (seed Eqs. 32-47)
    hertz_method: fit                    # Hertz m, n: fit (seed Eqs. 46-47) or exact (complete elliptic integrals)
    dcc_iterations: 3                    # fixed-point passes normal load <-> creep coefficients (3dof dcc) [-]
    gravitational_stiffness: true        # 2dof: lateral gravitational stiffness W lam/(a - lam r0)
    roll_coupling: true                  # 2dof: roll rate of seed Eq. 22 in the lateral creepage
    gyroscopic: true                     # 2dof: spin x roll-rate yaw moment I_y Omega phi_dot
    spin: true                           # 2dof: f12 and f22 spin terms of seed Eqs. 24-25
    spin_moment: true                    # 2dof, bogie, car: each contact's spin moment M_z = f12 xi_y - f22 xi_sp of seed Eq. 25 (false: none, DYTSI's contact: its creep forces F_x, F_y only, MODEL.md 17.1)
    load_transfer: false                 # 2dof, bogie, car: each wheelset's wheel loads from its roll balance (the lateral contact forces' lever r0, the suspension's roll moment, the gyroscopic I_y Omega psi_dot) instead of W/2 each, in the creep saturation, DCC's coefficients and the normal loads' lateral part (MODEL.md 17.3)
    free_spin: false                     # 2dof, bogie, car: each wheelset's spin speed settles where its creep forces' torques about the axle cancel (DYTSI's wheelset spins freely, its BETA), instead of staying V / r_bar (MODEL.md 17.5)
    longitudinal_suspension: true        # 3dof: the yaw springs also restrain x (docs/MODEL.md E9)
    # --- operating point and integration ---
    speed: 20.0                          # forward speed V [m/s] [run time]
    axle_load: 0.0                       # external vertical load W_ext at the axle midpoint [N] [run time]
    time_step: 0.0005                    # fixed outer step of the RK4 stepper; substeps are added when stiff [s]
    initial_lateral_displacement: 0.001  # y at t = 0 and after a reset; starts hunting above the critical speed [m]
    # --- seed Table 2: mechanical parameters ---
    m: 1800.0                            # wheelset mass m_w [kg]
    Ix: 625.7                            # roll moment of inertia I_wx [kg m^2]
    Iy: 133.92                           # spin moment of inertia I_wy [kg m^2]
    Iz: 625.7                            # yaw moment of inertia; not in Table 2, = Ix (docs/MODEL.md E8) [kg m^2]
    r0: 0.533                            # wheel rolling radius [m]
    lam: 0.05                            # wheel conicity lambda [-]
    a: 0.7176                            # half track gauge [m]
    b: 1.0                               # half yaw-spring arm [m]
    Cy: 21000.0                          # lateral damping of the primary suspension [N s/m]
    Ky: 86700.0                          # lateral stiffness of the primary suspension [N/m]
    Kpsi: 86700.0                        # yaw (longitudinal) spring stiffness, Table 2's K_x [N/m]
    Kr: 16170000.0                       # lateral rail stiffness at the flange [N/m]
    delta: 0.00923                       # flange clearance [m]
    C1: 19230.0                          # yaw damper coefficient (seed Eq. 20) [N s/m]
    C2: 514000.0                         # yaw damper coefficient (seed Eq. 20) [N s^2/m^2]
    C3: 3112700.0                        # yaw damper coefficient (seed Eq. 20) [N s^3/m^3]
    C4: 5140000.0                        # yaw damper coefficient (seed Eq. 20) [N s^4/m^4]
    f11: 6728000.0                       # lateral creep coefficient (SCC) [N]
    f12: 1200.0                          # lateral/spin creep coefficient (SCC) [N m]
    f22: 1000.0                          # spin creep coefficient (SCC) [N m^2]
    f33: 6728000.0                       # longitudinal creep coefficient (SCC) [N]
    g: 9.81                              # gravitational acceleration [m/s^2]
    # --- contact constants the paper needs but omits (docs/MODEL.md section 3) ---
    E_w: 210000000000.0                  # Young's modulus of the wheel [Pa]
    nu_w: 0.28                           # Poisson's ratio of the wheel [-]
    E_r: 210000000000.0                  # Young's modulus of the rail [Pa]
    nu_r: 0.28                           # Poisson's ratio of the rail [-]
    wheel_transverse_curvature: 0.0      # 1/R'_w, wheel profile across the tread; 0 = cone [1/m]
    rail_rolling_curvature: 0.0          # 1/R_r, rail along the track; 0 = straight rail [1/m]
    rail_crown_radius: 0.3               # R'_r, rail head crown radius (R300 of UIC60/60E1) [m]
    # --- track irregularity (a seed-free extension, docs/MODEL.md section 9) ---
    track_irregularity: erri_low         # lateral alignment of the rails: none (the seed's perfect track), ERRI/ORE B176 low or high level, FRA class 1-6, or file
    track_scale: 0.25                    # factor on the alignment's amplitude (0.25: docs/MODEL.md 9.3 says why) [-]
    track_seed: 1                        # seed of the realisation: the same seed gives the same track [-]
    track_file: ""                       # CSV of distance [m], alignment [m] for track_irregularity `file`
    track_min_wavelength: 3.0            # shortest wavelength of the alignment (EN 14363: 3 m) [m]
    track_max_wavelength: 150.0          # longest wavelength of the alignment (EN 14363: 150 m) [m]
    # --- creep law: the seed's linear Kalker law or a saturated one (docs/MODEL.md section 11) ---
    creep_law: linear                    # tangential contact: linear (seed Eqs. 23-25, unsaturated), shen_hedrick_elkins (Johnson-Vermeulen saturation of the resultant) or polach (Polach 2000)
    friction_coefficient: 0.3            # wheel/rail friction mu that bounds the creep forces (saturated laws) [-]
    polach_ka: 1.0                       # Polach's reduction factor in the area of adhesion k_A (1: Kalker's initial slope) [-]
    polach_ks: 1.0                       # Polach's reduction factor in the area of slip k_S (1: Kalker's initial slope) [-]
    polach_friction_ratio: 1.0           # A = mu_inf / mu_0 of Polach's falling friction (1: constant friction) [-]
    polach_friction_decay: 0.0           # B of Polach's falling friction mu = mu_0 ((1 - A) exp(-B w) + A), w the slip speed [s/m]
    # --- running safety, EN 14363 / UIC 518 (docs/MODEL.md section 10) ---
    y_over_q_criterion: en14363          # derailment limit of the 2 m sliding mean of Y/Q: en14363 (y_over_q_limit) or nadal (from flange_angle_deg and nadal_friction)
    y_over_q_limit: 0.8                  # (Y/Q)_lim of EN 14363 [-]
    flange_angle_deg: 70.0               # flange angle gamma for Nadal's limit with the seed's cone; on profiles with a flange the profiles' own (the steepest contact angle, MODEL.md 12) [deg]
    nadal_friction: 0.36                 # flange/rail friction mu for Nadal's limit [-]
    prudhomme_alpha: 1.0                 # alpha of Prud'homme's limit alpha (10 + P0/3) kN on sum Y (1: locomotives and coaches, 0.85: freight wagons) [-]
    instability_frequency: 0.0           # centre f0 of the instability criterion's band f0 +- 2 Hz; 0 = the linear hunting frequency at the current speed and load [Hz]
    hold_on_derailment: true             # hold the simulation (ERROR) while a wheel's Y/Q exceeds its limit, as a derailment
    frame_peak_limit: 8.0                # bogie: peak criterion on the frame's band-passed lateral acceleration above each wheelset (docs/MODEL.md 16; set to your standard's value) [m/s^2]
    frame_peak_count: 6                  # bogie: successive peaks above frame_peak_limit that raise the peak criterion [-]
    # --- wheel and rail profiles and the track's geometry (docs/PROFILES.md); the seed's cone on knife-edge rails by default ---
    wheel_profile: cone                  # wheel profile: cone (the seed's, conicity lam), s1002, uic519a, uic519b, uic519h, uic519i (EN 15302 Annex D) or a profile file (two columns in mm, or SIMPACK .prw)
    wheel_profile_right: ""              # the right wheel's profile if it differs (as wheel_profile); empty = the same
    rail_profile: knife_edge             # rail profile: knife_edge (the seed's), 60e1, suic519a (EN 15302 Annex D, already inclined 1:20) or a profile file (two columns in mm, or SIMPACK .prr)
    rail_inclination: 0.025              # rail inclination as a slope (0.025 = 1:40, 0.05 = 1:20; 0 for a profile that comes inclined); not used by the knife edge [-]
    track_gauge: 1.435                   # track gauge between the gauge points, 14 mm below the rail tops [m]
    flange_back_spacing: 1.36            # distance between the wheels' flange back faces [m]
    wheel_radius_left: 0.0               # rolling radius of the left wheel at its taping line; 0 = r0 (with the cone model, whose radii are r0, only 0) [m]
    wheel_radius_right: 0.0              # rolling radius of the right wheel at its taping line; 0 = r0 [m]
    lateral_shift_max: 0.012             # the contact-geometry table covers lateral shifts of +- this [m]
    jump_width: 5.0e-05                  # width over which the dynamics' table passes a jump of the contact point, centred on the jump's located shift (0: the jump exactly, met by the stepper as a step of the forces; continuation's Newton needs a width, MODEL.md 12) [m]
    conicity_roll: false                 # equivalent conicity (EN 15302) from Delta r with the roll of the rigid wheelset solved (true) or each wheel on its own rail at zero roll (false: what Annex E's reference values need, docs/PROFILES.md); the contact-geometry table and the dynamics always solve the roll
    profile_smoothing: 0.0               # smoothing-spline penalty for measured profile files (0: interpolate the points) [-]
    contact_geometry: auto               # what the dynamics take the contact geometry from: seed (the seed's cone formulas, contact fixed at +-a; cone on knife_edge only), cone_table (the same geometry tabulated and interpolated as profiles are: the check of the table path), profiles (the contact-geometry table of the profiles, contact point moving), rsgeo (an RSGEO table of DTU's tools, rsgeo_file: its radii, angles, contact points, Hertz semi-axes and Kalker coefficients, the flange in it; the profiles unused); auto = seed for the cone on knife_edge, profiles otherwise (MODEL.md 12, 17.1)
    rsgeo_file: ""                       # the RSGEO file of contact_geometry rsgeo (DYTSI's input/RSGEO/*/RSGEO.dat format; `hunting rsgeo` writes one from the profiles)
    rsgeo_table: 0                       # which table of rsgeo_file (0: the first, DYTSI's at rest) [-]
    flange_model: auto                   # where the flange spring k_r takes hold: clearance (the seed's dead band, delta) or geometry (the profiles' flange point, where the contact angle is steepest; a profiles table only); auto = clearance with the seed's cone, geometry with profiles (MODEL.md 12)
    hertz_curvatures: auto               # the curvatures of DCC's Hertz ellipse: seed (the material section's constants, the same for both wheels) or profiles (each wheel's and rail's at its contact point from the contact-geometry table); auto = profiles on a profiles table with a rail profile, seed otherwise (MODEL.md 12.1)
    # --- the IMU model of every body that carries one (noise, bias, bias drift, rate, delay; docs/MODEL.md section 13) ---
    imu_rate: 200.0                      # IMU sample rate [Hz]
    imu_delay: 0.0                       # IMU output delay, in whole samples (rounded to the sample period) [s]
    frame_imu_height: 0.0                # bogie: height of the frame's IMUs (above each wheelset, x = +-b) above the frame's centre of mass [m]
    imu_seed: 1                          # seed of the IMU's noise and bias draws: the same seed, the same measurements [-]
    imu_bias_model: gauss_markov         # bias drift: a first-order Gauss-Markov process (bias instability the stationary standard deviation, with its correlation time) or a random walk (bias instability its standard deviation after 1 s)
    imu_bias_correlation_time: 100.0     # correlation time of the Gauss-Markov bias (Gazebo dynamic_bias_correlation_time) [s]
    accel_noise_density: 0.00023         # accelerometer white noise density (an industrial MEMS IMU: 23 ug/sqrt(Hz)); the per-sample standard deviation is it times sqrt(imu_rate) [m/s^2/sqrt(Hz)]
    accel_bias: 0.0                      # accelerometer turn-on bias, mean (Gazebo bias_mean), each axis [m/s^2]
    accel_bias_stddev: 0.0               # spread of the accelerometer turn-on bias, drawn once per run (Gazebo bias_stddev) [m/s^2]
    accel_bias_instability: 0.00013      # accelerometer bias drift (Gazebo dynamic_bias_stddev; random walk: per sqrt(s)) [m/s^2]
    gyro_noise_density: 0.00014          # gyroscope white noise density (0.008 deg/s/sqrt(Hz)) [rad/s/sqrt(Hz)]
    gyro_bias: 0.0                       # gyroscope turn-on bias, mean, each axis [rad/s]
    gyro_bias_stddev: 0.0                # spread of the gyroscope turn-on bias, drawn once per run [rad/s]
    gyro_bias_instability: 3.9e-05       # gyroscope bias drift (8 deg/h; random walk: per sqrt(s)) [rad/s]
    # --- actuators on each wheelset: a lateral force and a yaw torque through a first-order lag with rate and magnitude limits (docs/MODEL.md section 14) ---
    actuator_bandwidth: 20.0             # -3 dB bandwidth of the actuators' first-order lag (an electromechanical actuator of active wheelset control: 10-30 Hz) [Hz]
    lateral_force_limit: 20000.0         # largest lateral force an actuator applies to its wheelset [N]
    lateral_force_rate_limit: 1000000.0  # fastest change of the applied lateral force [N/s]
    yaw_torque_limit: 10000.0            # largest yaw torque an actuator applies to its wheelset [N m]
    yaw_torque_rate_limit: 500000.0      # fastest change of the applied yaw torque [N m/s]
    # --- the example controller's law, yaw-rate damping (model/control.py): what yaw_damper_controller runs and, with closed_loop, what the analyses close the loop with (docs/MODEL.md section 14) ---
    closed_loop: false                   # the analyses (critical-speed, map) close the loop with the law below
    yaw_rate_gain: 20000.0               # K of the yaw torque -K x the filtered yaw rate [N m s/rad]
    controller_period: 0.005             # the law's sampling period T (the IMU's stamps) [s]
    yaw_rate_filter: 0.0                 # first-order low-pass on the yaw rate; 0: none [Hz]
    # --- model bogie: the Cooperrider bogie's frame, suspension and wheelsets (docs/MODEL.md section 15; values from DTU's DYTSI Cooperrider input, each with its source); the wheel/rail contact is the wheelset section's and wheel_rail's ---
    bogie_wheelset_mass: 1022.0          # mass of each wheelset (replaces wheelset.m for the bogie; DYTSI CPP) [kg]
    bogie_wheelset_yaw_inertia: 678.0    # yaw inertia of each wheelset (replaces wheelset.Iz; DYTSI CPP) [kg m^2]
    bogie_wheelset_spin_inertia: 80.0    # spin inertia of each wheelset, the gyroscopic term (replaces wheelset.Iy; DYTSI CPP) [kg m^2]
    frame_mass: 2918.9                   # bogie frame mass (DYTSI CPP); up to 1e9: a frame held still [kg]
    frame_yaw_inertia: 6780.0            # frame yaw inertia (DYTSI CPP) [kg m^2]
    frame_roll_inertia: 6780.0           # frame roll inertia (DYTSI CPP) [kg m^2]
    carried_mass: 22194.0                # car-body mass the bogie carries: its weight shares the normal loads only (half of DYTSI CPP's 44388 kg car body, which runs straight) [kg]
    semi_wheelbase: 1.074                # half the axle distance: wheelsets at +-this from the frame centre (DYTSI XML u2) [m]
    frame_height: 0.0762                 # height of the frame's centre of mass above the axles, where the primary lateral springs act (DYTSI XML h1) [m]
    primary_lateral_stiffness: 1823000.0 # primary lateral spring, per side (DYTSI XML k1) [N/m]
    primary_lateral_damping: 0.0         # primary lateral damper, per side (DYTSI XML D5) [N s/m]
    primary_longitudinal_stiffness: 3646000.0 # primary longitudinal spring, per side: with the lever, the wheelset's yaw stiffness 2 k2 s1^2 (DYTSI XML k2) [N/m]
    primary_lever: 0.62                  # lateral half-distance of the primary springs (DYTSI XML s1) [m]
    primary_vertical_stiffness: 3646000.0 # primary vertical spring, per side: the frame's roll stiffness 4 k3 s1^2 (DYTSI XML k3) [N/m]
    secondary_lateral_stiffness: 182300.0 # secondary lateral spring frame - car body, per side (DYTSI XML k4) [N/m]
    secondary_lateral_damping: 29200.0   # secondary lateral damper, per side (DYTSI XML D2) [N s/m]
    secondary_lateral_height: 0.6584     # height of the secondary lateral elements above the frame's centre of mass (DYTSI XML s2) [m]
    secondary_vertical_stiffness: 333300.0 # secondary vertical spring, per side: roll stiffness 2 k5 s3^2 (DYTSI XML k5) [N/m]
    secondary_vertical_damping: 20000.0  # secondary vertical damper, per side (DYTSI XML D1) [N s/m]
    secondary_vertical_lever: 0.68       # lateral half-distance of the secondary vertical elements (DYTSI XML s3) [m]
    primary_vertical_seat_height: 0.0    # height above the frame's centre of mass where the primary vertical springs hold the frame, for their preload's roll moment (MODEL.md 17.4; DYTSI XML v1 = 0.6488; 0: the preloads' moments left out) [m]
    secondary_vertical_seat_height: 0.0  # height above the frame's centre of mass where the secondary vertical springs bear on the frame, for their preload's roll moment (MODEL.md 17.4; DYTSI XML v1 + v2 = 0.9488; 0: left out) [m]
    secondary_yaw_stiffness: 903350.0    # secondary yaw (torsional) spring frame - car body (DYTSI XML k6, which its car model does not use: it has the yaw dampers below instead) [N m/rad]
    secondary_yaw_damping: 0.0           # secondary longitudinal yaw damper, per side (DYTSI XML D6 = 166669 in its car; 0 here: the classical bogie has the torsional spring) [N s/m]
    yaw_damper_lever: 1.35               # lateral half-distance of the yaw dampers (DYTSI CPP a + l1 + l2) [m]
    bogie_flange_clearance: 0.00923      # flange clearance of the dead-band flange spring, the cone's (seed Table 2: Kaas-Petersen's own value was not reachable, docs/MODEL.md 15) [m]
    bogie_flange_stiffness: 16170000.0   # lateral rail stiffness at the flange (seed Table 2, as the clearance) [N/m]
    # --- model car: a car body on two bogies of the bogie section (docs/MODEL.md section 17; values from DTU's DYTSI Cooperrider car, each with its source) ---
    car_body_mass: 44388.0               # car body mass (DYTSI CPP); half of its weight on each bogie (replaces carried_mass for the car) [kg]
    car_body_yaw_inertia: 5600000.0      # car body yaw inertia (DYTSI CPP Iz) [kg m^2]
    car_body_roll_inertia: 280000.0      # car body roll inertia (DYTSI CPP Ix) [kg m^2]
    bogie_half_spacing: 7.5              # half the distance between the bogie centres (DYTSI XML u1) [m]
    car_body_seat_height: 0.9            # height of the car body's centre of mass above the seats of the secondary lateral springs (DYTSI XML h2 - s2 = 1.5584 - 0.6584) [m]
    car_body_vertical_seat_depth: 0.0    # depth below the car body's centre of mass where the secondary vertical springs bear on it: their preload m_c g gives the roll moment m_c g v4 phi_c (MODEL.md 17.4; DYTSI XML v4 = 0.3096; 0: left out) [m]
    # --- sim_node settings (the model ignores them) ---
    publish_rate: 100.0                  # output rate in sim time, at most 1/time_step [Hz]
    real_time_factor: 1.0                # sim seconds per wall second; 0 = as fast as possible [-] [run time]
    publish_clock: true                  # publish sim time on /clock (header stamps are sim time; README 'Time')
    flange_hold_time: 1.0                # flange_contact stays true this long (sim time) after the last contact [s]
    diagnostics_rate: 1.0                # /diagnostics rate, plus one message on every change [Hz]
    marker_rate: 20.0                    # wheelset_markers rate in sim time; 0 = no markers [Hz]
    marker_exaggeration: 20.0            # scale of the lateral motion (y, yaw, roll) in wheelset_markers [-] [run time]
    marker_force_scale: 2.0e-05          # length of the creep-force arrows in wheelset_markers per newton [m/N]
    record: false                        # record every output and accepted command to an MCAP bag
    record_path: ""                      # bag folder; empty = runs/sim_<UTC time>_<pid> in the working directory
    record_split_size: 0.0               # start a new .mcap file of the bag after this much; 0 = never [MB]
    record_split_duration: 0.0           # start a new .mcap file after this much sim time; 0 = never [s]
    foxglove_port: 0                     # Foxglove WebSocket server on this TCP port (8765 is Foxglove's); 0 = off [-]
    foxglove_host: 127.0.0.1             # address the Foxglove server binds to (0.0.0.0: every interface)
    executor: events                     # rclpy executor of `ros2 run`: Jazzy's EventsExecutor (rclpy.experimental; half the CPU per simulated second, bench/bench_publish.py), or SingleThreadedExecutor
    stepping: free                       # free: sim time runs on its own (real_time_factor); lockstep: it advances only when asked, a control period at a time (cmd/step, the ~/step service)
    synchronous: false                   # lockstep: each control period waits for a cmd/yaw_torque or cmd/lateral_force stamped with its start (a controller answering the IMU), at most sync_timeout
    control_period: 0.005                # a control period: the lockstep's unit, a whole number of time steps [s]
    sync_timeout: 1.0                    # synchronous: wall time a period waits for its command before it steps on with the last one held (counted on /diagnostics) [s]
    publisher_thread: true               # DDS writes from a thread of their own, through rcl with the GIL released (ros/outbox.py; bench/bench_publish.py); false: on the stepping thread
