# DTU's DYTSI Cooperrider car (issue 35, docs/MODEL.md 17.1): the parameters of its
# inputs input/InputFiles/input{Transient,Bifurcation}-Cooperrider*.xml (XML, the
# CooperriderOrthogonalModel both name) and of src/Models/CooperriderOrthogonalModel.cpp
# (CPP: masses, inertias, mu, G, which its XML does not carry). Values not listed are the
# schema's defaults (config/wheelset.yaml), which are DYTSI's where they are the bogie's
# and car's (docs/PARAMETERS.md names each source). DYTSI is LGPL-3: its values are cited,
# its table is read from its own folder (bench/peer_dytsi.sh runs from there), none of its
# files is in this repository.
#   hunting critical-speed --config config/dytsi_cooperrider.yaml \
#       --set rsgeo_file=/tmp/dytsi-peer/input/RSGEO/1o40/RSGEO.dat
/**:
  ros__parameters:
    model: car
    contact: dcc                           # DYTSI: creep coefficients from the table's N, a, b, C_ij
    creep_law: shen_hedrick_elkins         # DYTSI WheelSetComponent: Shen-Hedrick-Elkins saturation
    friction_coefficient: 0.15             # CPP mu = 0.15
    contact_geometry: rsgeo
    rsgeo_file: RSGEO/1o40/RSGEO.dat       # XML RSGEO_Path (relative to DYTSI's input folder)
    rsgeo_table: 0                         # DYTSI: "the zero table is the one active at rest"
    lateral_shift_max: 0.017               # the table's range, DYTSI's MAX_DISPL (derailment)
    r0: 0.42488                            # DYTSI takes r0 from the table at zero shift (XML r0 0.425 places bodies only)
    # DYTSI's shear modulus, written G = 2.1e11 / (2 (1 - 0.27)) = 1.4384e11 Pa in CPP (the
    # usual E / (2 (1 + nu)) is 8.27e10): Young's moduli chosen so that this project's
    # E / (2 (1 + nu)) gives DYTSI's value with nu = 0.27 (E enters nothing else on an RSGEO
    # table: its semi-axes are the table's)
    E_w: 365342465753.42466
    E_r: 365342465753.42466
    nu_w: 0.27
    nu_r: 0.27
    # DYTSI's wheelset roll and lift are deviations from the table's rolled contact (its
    # transient keeps |phi| < 1e-5 rad where the table's own roll is 1e-3): no kinematic
    # roll rate in its creepages, no gyroscopic moment from it, and no spin moment in its
    # creep forces (F_x, F_y only). MODEL.md 17.1: what the project's own (true) change.
    # DYTSI's wheels carry what its wheelset's roll balance gives them (its quasi-elastic
    # contact: 50-84 kN per wheel over its 125 m/s cycle): load_transfer, the quasi-static
    # roll balance of each wheelset (MODEL.md 17.3)
    load_transfer: true
    free_spin: true                        # DYTSI's wheelsets spin freely (WheelSetComponent BETA: I_y beta' = T_L + T_R)
    roll_coupling: false
    gyroscopic: false
    spin_moment: false
    bogie_flange_clearance: 0.05           # no dead-band flange spring: the table carries the flange
    secondary_yaw_stiffness: 4065075.0       # XML k6 = 903350 N/m, a longitudinal spring per side at the yaw dampers' +-1.5 m (CooperriderOrthogonalModel.cpp): 2 k6 1.5^2 N m/rad
    secondary_yaw_damping: 166669.0        # XML D6
    yaw_damper_lever: 1.5                  # CPP a + l1 + l2 + l3/2 = 0.75 + 0.30 + 0.30 + 0.15 (the yaw dampers' and springs' lateral place)
    car_body_yaw_inertia: 500000.0           # CooperriderOrthogonalModel.cpp Iz (CooperriderModel.cpp: 5.6e6)
    car_body_roll_inertia: 280000.0          # CPP Ix
    car_body_mass: 44388.0                 # CPP
    bogie_half_spacing: 7.5                # XML u1
    car_body_seat_height: 0.9              # XML h2 - s2 = 1.5584 - 0.6584
    # DYTSI's vertical springs are preloaded with the weight above them and push along z
    # only (VerticalSpring.cpp), at their seats rolled with the body: the preloads' roll
    # moments (MODEL.md 17.4), the seats from CPP's connection points
    car_body_vertical_seat_depth: 0.3096   # XML v4: secondary vertical springs on the car body at z = -v4
    secondary_vertical_seat_height: 0.9488 # XML v1 + v2: and on the frame at z = v1 + v2
    primary_vertical_seat_height: 0.6488   # XML v1: primary vertical springs on the frame at z = v1
    track_irregularity: none               # DYTSI: straight perfect track (Radius 1e99, no irregularity)
    speed: 40.0                            # the transient input's
    initial_lateral_displacement: 0.0001   # XML: the leading wheelset's Y (the transient also starts the trailing bogie's leading one at 8 mm)
    time_step: 0.0001
