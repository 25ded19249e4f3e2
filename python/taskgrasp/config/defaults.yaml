# taskgrasp parameters: the one place for them. Thesis values (section, appendix) are noted.
# Lengths in m, angles in degrees here (converted to rad in the typed config), times in s.

threads: 0            # 0: TASKGRASP_THREADS or all hardware threads

sensors:
  hokuyo:             # Hokuyo URG-04LX on the wrist (2.2)
    beams: 682
    fov_deg: 239.77   # 0.352 deg a step
    min_range: 0.02
    max_range: 5.6
    range_sigma: 0.01
    max_incidence_deg: 80.0   # no return when the beam is more oblique than this to the surface
    sweep_deg: 40.0           # wrist pan of one 3D scan, centred on the view pose
    sweep_step_deg: 0.25      # pan between consecutive scan lines
    scan_rate_hz: 10.0
  velodyne:           # Velodyne HDL-32E on the mast (2.2)
    lasers: 32
    min_elevation_deg: -30.67
    max_elevation_deg: 10.67
    azimuth_steps: 2250       # 0.16 deg
    min_range: 0.5
    max_range: 70.0
    range_sigma: 0.02
    max_incidence_deg: 85.0
    mast_height: 1.80         # above the base footprint frame B
  sick:               # SICK LMS100 on the base front, for 2-D localisation (DESIGN.md; docs/localisation.md)
    fov_deg: 270.0
    resolution_deg: 0.5       # 541 beams
    min_range: 0.5            # the LMS100's 0.5 - 20 m
    max_range: 20.0
    range_sigma: 0.012        # the data sheet's statistical error (1 sigma)
    max_incidence_deg: 85.0
    scan_rate_hz: 50.0
    mount: [0.30, 0.0, 0.25]  # in B (m): behind the PowerBot's front bumper (x 0.37), below the table tops
    mount_yaw_deg: 0.0
  depth_camera:       # simulated Kinect-like depth camera (docs/raw_clouds.md); not on the robot
    width: 640
    height: 480
    fx: 525.0                 # px; the Kinect v1 intrinsics of the TUM RGB-D / ROS defaults
    fy: 525.0
    cx: 319.5
    cy: 239.5
    min_range: 0.5            # m of depth (z), the Kinect v1 window
    max_range: 4.0
    noise_a: 0.0016           # 1/m: sigma_z = a z^2, 4 cm at 5 m (Khoshelham & Elberink 2012)
    max_incidence_deg: 75.0   # no return more oblique than this (structured light fails there)

perception:
  normals_k: 16               # neighbours of the PCA normal estimate
  voxel_leaf: 0.004           # appendix B: leaf_x/y/z
  outlier_k: 12               # appendix B: meank
  outlier_std: 2.0            # appendix B: std_thresh
  table:
    distance_threshold: 0.02  # ~3 sigma of the Hokuyo's vertical noise on the table at 1.2 m
    max_iterations: 1000
    max_tilt_deg: 15.0
  raw_cloud:                  # sensor clouds given to plan (docs/raw_clouds.md)
    leaf: 0.004               # m, downsampling of the raw cloud (voxel_leaf: appendix B)
    plane_leaf: 0.03          # m, the coarser copy RANSAC searches for planes (inliers are then taken at leaf)
    up_tolerance_deg: 50.0    # supporting plane within this of the guessed up (a camera pitched <= 50 deg)
    ransac_points: 5000       # RANSAC scores planes on at most this many of them (drawn; the fit uses all)
    max_planes: 8             # planes tried, largest first (floor, walls seen from the front, table, shelves)
    min_plane_points: 50      # a supporting plane holds this many points at plane_leaf (21 x 21 cm)
    cluster_tolerance: 0.02   # m, Euclidean clustering of the points above the plane
    min_cluster_points: 30    # smaller clusters are noise or fragments
    max_object_height: 0.5    # m above the plane; V_o is 0.30 m tall, a bottle 0.33 m
    max_object_width: 0.6     # m, the longest horizontal side of V_o (50 x 60 cm): wider is furniture
    rest_tolerance: 0.04      # m: an object's lowest point is this near the plane (it stands on it)
    completion: symmetry      # one view: mirror the object about its best vertical symmetry plane (Bohg et al. 2011), or none
    symmetry_step_deg: 10.0   # plane normals tried about z, [0, 180)
    symmetry_offsets: [-0.02, 0.12]   # m, plane offsets from the observed centroid (the hidden half lies behind)
    symmetry_offset_step: 0.005       # m
    free_space_tolerance: 0.01        # m: a mirrored point this much nearer than the observed surface is in free space

registration:                 # GICP_3P / GICP_6P (3.5, appendix B); prepare_scan uses the
                              # perception section (voxel_leaf, outlier_k, outlier_std, normals_k)
  method: gicp6p              # gicp6p or gicp3p
  max_iterations: 200         # appendix B
  max_correspondence_distance: 0.125  # appendix B, m
  transformation_epsilon: 1.0e-10     # appendix B (squared translation, m^2; 1 - cos angle)
  fitness_epsilon: 0.001      # appendix B euclidean_fitness_epsilon (relative change)
  normal_scale: 1.0           # appendix B alpha_n: weight of the normal in the 6D feature
  gate: feature               # GICP_6P pairs gated by the 6D (feature) or the xyz distance
  covariance_k: 20            # neighbours of the GICP covariances (PCL default)
  covariance_epsilon: 0.001   # plane regularisation of the covariances (PCL default)
  max_inner_iterations: 10    # Levenberg-Marquardt steps per correspondence search
  mahalanobis_per_step: true  # recompute the pairs' weights at every step (false: once per search,
                              # as PCL does: ~2x faster, a different path; docs/registration.md)
  min_points: 80              # appendix B min_cloud_size
  min_correspondences: 10
  merge_leaf: 0.0065          # appendix B icp_leaf: model downsampling after a merge, m
  failure_ts: 0.05            # 3.7.2: registration failed when TS > 5 cm, m
  coarse:                     # correlative search over the base's x, y, yaw before GICP
    enabled: true             # (docs/registration.md); the modelling loop's initial guess
    max_offset: 0.30          # m, half-width of the offset window: 2 x (15 cm base error)
    offset_step: 0.01         # m
    max_yaw_deg: 12.0         # 2 x the 5 deg base yaw error, plus margin
    yaw_step_deg: 1.0
    radius: 0.015             # m, a point matches a target point this close with a similar normal
  planar: false               # GICP moves x, y and yaw only (register_scans' default)
  loop_planar: true           # the modelling loop's GICP moves x, y and yaw only: the base's
                              # error; with the table left out nothing else holds roll / pitch
  exclude_table: true         # the modelling loop registers the points above the table plane
                              # only: the table patch, cut by the box O at the believed pose, is
                              # the same square in every scan and holds GICP at the odometry
                              # guess (docs/registration.md)
  free_margin: 0.02           # m: a registered scan point in a cell the object map M holds free,
  max_free_share: 0.035       # this far from every occupied cell, contradicts M; a scan whose share
                              # of such points is larger is not merged (docs/modelling.md)
  trust:                      # the quality report's verdict (docs/registration.md, "Trust")
    inlier_distance: 0.02     # m: a source point with a target point this close is an inlier (2 x noise)
    min_overlap: 0.3          # untrusted below this inlier share of the source points
    max_rmse: 0.012           # m: untrusted above this inlier RMS distance
    max_condition: 30.0       # degenerate above this condition number of the x / y / yaw information
  retry_distance_factor: 2.0  # the loop retries an untrusted registration once from the initial guess
                              # with this times max_correspondence_distance (and the planar search)
  merge_degenerate: true      # a registration untrusted only as degenerate is merged: the scan cannot
                              # fix its free direction, and the model is the same along it

scene:                        # defaults of preset and YAML scenes
  room:
    center_xy: [1.0, 0.0]
    size: [6.0, 6.0]
    wall_height: 2.5
    wall_thickness: 0.1
    floor_thickness: 0.05
  table:
    center_xy: [1.3, 0.0]
    yaw_deg: 0.0
    size: [0.8, 1.2]
    height: 0.72
    top_thickness: 0.04
    leg_width: 0.05
  object_xy: [1.3, 0.0]       # where a single preset object stands
  object_region: [0.70, 0.70, 0.50]   # box O around the object(s), 3.7.1

world_octree:                 # world octree W (2.7; 3.7.1 / appendix B sensor model)
  resolution: 0.10            # leaf edge, m
  prob_hit: 0.7
  prob_miss: 0.07
  clamp_min: 0.25
  clamp_max: 0.97
  max_range: 7.5              # beams are cut here; returns further away free space only
  occupancy_threshold: 0.5    # occupied at or above, free below
  initial_occupancy: 0.7      # every room leaf starts occupied (unseen space is an obstacle)
  room_margin: 0.10           # the room box is the scene's room grown by this much (one leaf: floor and walls are in W), m
  footprint: [[-0.385, -0.350], [-0.545, -0.280], [-0.545, 0.280], [-0.385, 0.350],
              [0.205, 0.350], [0.370, 0.280], [0.370, -0.280], [0.205, -0.350]]  # PowerBot, B frame (appendix B)
  footprint_height: 2.0       # notch filter: the volume above the footprint up to this height, m
  wrist_box: [0.30, 0.30, 0.30]   # Velodyne self-filter box around the wrist (gripper), m
  base_box: [0.95, 0.75, 1.95]    # eye-in-hand self-filter box: base, arm column and Velodyne mast (B frame, from the floor), m

scan:
  view: [180.0, 30.0, 1.2]    # default viewpoint: azimuth deg, elevation deg, distance m

grasp:                        # grasp planner (thesis chapter 4, table 4.1; appendix A)
  gripper: sdh                # sdh, parallel, or the path of a gripper YAML file
  types: []                   # grasp types to plan; empty: every type of the gripper but its on_request ones
  voxel: 0.01                 # V_res, m (table 4.1: typically 0.01 - 0.015)
  bin_deg: 30.0               # histogram bin and orientation step (pi/6; pi/12 = 15)
  bin_tolerance_deg: 5.0      # object normals this close to a bin edge count on both sides (0: hard bins)
  search:                     # [start, stop) ranges at bin_deg steps, or {values: [...]}
    roll_deg: [0.0, 360.0]
    pitch_deg: [-90.0, 30.0]  # negative pitches point the approach down at the table
    yaw_deg: [0.0, 360.0]
  normal_threshold: 0.7794228634059948   # n_th = 0.9 cos(pi/6)
  object_box: auto            # V_o: auto (the cloud's bounds + box_margin) or [sx, sy, sz] m
  box_center: auto            # auto (the cloud's bounds' centre) or [x, y, z] in W
  box_margin: 0.02
  backend: auto               # auto (the faster by an operation count), fft or sparse
  penalty: -255               # value of constraint voxels
  max_memory_mib: 1024        # bound on the grids and FFT buffers
  table: auto                 # auto (segment it from the cloud), none, or a table height in m
  table_tolerance: 0.0        # how far a gripper box corner may dip below the table, m
  suppress_neighbours: true   # one grasp per orientation and 3x3x3 voxels (the best correlation)
  quality: true               # force closure and epsilon (appendix A)
  quality_limit: 0            # force closure (a linear programme) for at most this many distinct
                              # contact sets, best first (0: all)
  epsilon_limit: 5            # epsilon (the 6-D hull) for the first this many of them in closure
  friction: 0.8               # mu of the friction cones (appendix A)
  cone_edges: 6               # 6 edges: the pyramid keeps >= cos(30 deg) of the cone
  patch_radius: 0.01          # finger patch radius, m (0: point contacts)
  patch_points: 3
  task: none                  # none, handover or secure (4.6.6)
  hand_check: true            # rank last the grasps whose open SDH, swept along the approach, comes
  hand_table_margin: 0.0      # closer than this (m) to the table plane (0: goes below it) or holds more
  hand_max_points: 2          # than hand_max_points model points (one or two: noise); grasp/hand_clearance.py
  level_pinch_deg: 15.0       # pinches (two-finger types) whose closing axis leaves the table plane by more than
                              # this (deg) go after the level ones (null: off); grasp/pinch.py, docs/grasp.md

object_map:                   # object map M (2.8, 3.4.1; appendix B, model octomap server)
  resolution: 0.008
  prob_hit: 0.75
  prob_miss: 0.35
  clamp_min: 0.12
  clamp_max: 0.98
  max_range: 5.0
  free_below: 0.4             # p_min of 3.4.1 (the thesis gives no value): one miss (0.35) is free
  occupied_above: 0.6         # p_max: one hit (0.75) is occupied

nbv:                          # next-best-view candidates and ranking (3.3, 3.4.2, 3.7.1)
  views: 300
  inner_radius: 1.0
  outer_radius: 1.5
  height_range: [0.9, 1.4]    # z in W of the ring: the arm's reach band
  omega: 0.4                  # desired frontier share (swept 0.3 .. 0.7 in 3.7.2)
  min_count: 10               # a view needs more occupied and more frontier hits than this
  selector: cr                # cr, random or frontier
  beam_stride: 4              # ranking casts every 4th Hokuyo beam ...
  line_stride: 8              # ... of every 8th sweep line

robot:                        # the mobile manipulator (2.2, 2.6; DESIGN.md): hardware/urdf/taskgrasp_robot.urdf
  urdf: default               # default (the packaged URDF) or the path of a URDF file
  frames:                     # thesis frames -> URDF links
    B: base_footprint
    A: arm_base_link
    E: hokuyo_frame
    G: grasp_frame
  arm_joints: [arm_joint_1, arm_joint_2, arm_joint_3, arm_joint_4, arm_joint_5, arm_joint_6]
  home_deg: [0.0, -30.0, 105.0, 0.0, -75.0, 0.0]  # folded over the footprint, hand up (2.5.4)
  hand_open_deg:              # SDH pose while the arm moves (fingers spread, distal links parallel)
    sdh_knuckle_joint: 0.0
    sdh_finger_1_proximal_joint: -20.0
    sdh_finger_1_distal_joint: 20.0
    sdh_finger_2_proximal_joint: -20.0
    sdh_finger_2_distal_joint: 20.0
    sdh_thumb_proximal_joint: -20.0
    sdh_thumb_distal_joint: 20.0
  hand_joints:                # the URDF joints of physics.hand's fingers (proximal, distal) and of the
    rotation: [sdh_knuckle_joint]   # fingers' rotation: the pre-shape of a grasp type at G_p and on the
    thumb: [sdh_thumb_proximal_joint, sdh_thumb_distal_joint]   # line G_p -> G_f is that type's open
    finger_a: [sdh_finger_1_proximal_joint, sdh_finger_1_distal_joint]   # posture in the MuJoCo trial
    finger_b: [sdh_finger_2_proximal_joint, sdh_finger_2_distal_joint]   # (docs/mission.md "Pre-shape")
  collision_padding: 0.0      # m added to the URDF's collision shapes (already 1 cm larger, 2.10)
  ik:
    position_tolerance: 0.005       # 3.7.1: 0.5 cm
    orientation_tolerance_deg: 1.0  # 3.7.1: 1 deg
    max_iterations: 100             # damped-least-squares steps per attempt
    max_attempts: 30                # seeded attempt + random restarts
    time_budget: 0.05               # s per solve (0: attempts only)
    damping: 0.02
    max_step_deg: 20.0              # largest joint change of one step

planning:                     # base poses, arm and base motion (2.9, 3.6, 3.7.1, appendix B)
  floor_clearance: 0.10       # m: W's leaf holding the floor surface (0 - 0.1 m) is marked by floor
                              # returns; costmap and base-freedom tests start above it
  arm:                        # RRT-Connect in joint space against W
    time_limit: 5.0           # s
    simplify_time: 0.5        # s of shortcutting
    motion_check_fraction: 0.005   # OMPL's motion-check step (fraction of the joint-space extent)
    fine_resolution: 0.0      # m between re-checked states (0: half the smallest collision shape)
    goal_ik_attempts: 20      # IK solutions tried for a collision-free goal configuration
  cartesian:                  # the straight line G_p -> G_f
    step: 0.01                # m between waypoints
    angle_step_deg: 2.0
    max_joint_step_deg: 14.3  # IK continuity: largest joint change between waypoints
  reach:                      # grasp reachability used by the base-pose ranking
    pregrasp_tries: 2         # IK solutions of G_p tried as the line's start
    ik_attempts: 4            # IK attempts per G_p solution
  modelling_base:             # 2.9.1
    samples_per_view: 20
    keep_per_view: 0          # 0: keep every accepted pose
  grasp_base:                 # 2.9.2
    samples: 200              # drawn in the annulus; those not free in W are dropped (counted): in the
                              # missions 3 of 4 are, and 60 left 2 - 7 free poses (docs/mission.md)
    inner_radius: 0.385       # m: the navigation inflation radius (appendix B)
    outer_radius: 1.10        # m: dexterous reach from the object (A 0.10 m ahead of B + 1.0 m)
  reservoir:                  # 3.6.1, 4.8.2
    box: [0.30, 0.30, 0.10]   # m
    spacing: 0.05             # m between clones on each axis (147 clones)
    keep: 50
  costmap:                    # appendix B
    resolution: 0.025
    max_height: 2.0           # max_obstacle_height
    inflation_radius: 0.385
  navigation:                 # 3.7.1 speed limits
    max_speed: 0.7            # m/s
    max_turn_rate_deg: 57.3   # deg/s
    grasp_max_speed: 0.15     # m/s while grasping
    grasp_max_turn_rate_deg: 14.3
    footprint: true           # plan the footprint too, not only the centre: clear of the obstacles W has
                              # seen along shortcuts, kept away from them by clearance_cost (extra cost a
                              # step, at a seen obstacle, 0 at the footprint's 0.61 m radius), and a
                              # straight final approach of `approach` m along the goal's heading
    clearance_cost: 4.0
    approach: 0.5             # m
    start_escape: 0.15        # m: a start whose centre W's inflation covers (localised after a stop, the believed
                              # pose can lie a few cm inside the band) first moves straight to the nearest free
                              # cell this close, the body clear of seen obstacles (the base tolerance, 3.7.1); 0: off
physics:                      # MuJoCo grasp-and-lift trials (4.8.2, appendix A); docs/physics.md
  timestep: 0.002             # s; 5x below the finger's 40 ms natural period (kp, link inertia)
  solver: newton
  iterations: 50
  tolerance: 1.0e-8
  cone: elliptic              # friction cones as the force-closure test assumes
  impratio: 10                # frictional/normal impedance ratio: elliptic cones slip less
  friction: [0.8, 0.008, 0.0001]   # sliding mu (appendix A), torsional (m, mu x 1 cm patch), rolling (m)
  condim: 4                   # normal, two tangential and torsional friction (soft fingertips)
  contact_solref: [0.005, 1.0]     # contact time constant (s, >= 2 timesteps) and damping ratio
  contact_solimp: [0.95, 0.99, 0.001, 0.5, 2.0]
  density: 400.0              # kg/m^3 of every object (mass and inertia from its convex pieces)
  control_period: 0.01        # s between controller updates (mocap, finger set-points)
  coacd:                      # convex decomposition of user meshes without given convex parts
    threshold: 0.05           # concavity bound (CoACD's default)
    max_convex_hull: 16       # at most this many pieces (-1: no bound)
    preprocess_resolution: 50
    mcts_iterations: 150      # CoACD's search effort (its defaults); lower is faster and coarser
    mcts_nodes: 20
    seed: 0
  hand:                       # Schunk SDH (DESIGN.md): palm frame P at the palm base, +z out of the palm
    mass: 1.95                # kg, the whole hand
    finger_mass: 0.12         # kg a finger (proximal 60 %, distal 40 %); the palm takes the rest
    palm_size: [0.10, 0.11, 0.0745]   # palm box (x, y, z) from P's origin up to the knuckles, m
    wrist_radius: 0.04        # wrist/arm flange cylinder behind the palm, m
    wrist_length: 0.08
    grasp_offset: 0.15        # G this far in front of the palm base along +z (DESIGN.md; the YAML's wrist box is the palm)
    thumb_knuckle: [-0.038, 0.0, 0.0745]
    finger_knuckle: [0.019, 0.033, 0.0745]   # and its mirror at -y: the two rotating fingers
    proximal_length: 0.0865
    distal_length: 0.0685
    link_radius: 0.01         # capsule links, m (SDH fingers are about 2 cm wide)
    kp: 5.0                   # position-servo gain of every finger joint, N m / rad
    kv: 0.05                  # servo damping, N m s / rad
    proximal_torque: 2.1      # N m, the SDH's proximal limit
    distal_torque: 1.4        # N m, the SDH's distal limit
    joint_damping: 0.02       # N m s / rad
    armature: 0.0002          # kg m^2 of each finger joint's rotor
    weld_solref: [0.02, 1.0]  # mocap-palm weld: time constant (s) and damping ratio (a compliant arm)
    weld_solimp: [0.5, 0.5, 0.001, 0.5, 2.0]   # impedance 0.5: a blocked palm feels the spring, not 19x it
    weld_torquescale: 20.0    # m: rotation errors weigh like 20 m of offset (a stiff wrist; 1 let a 0.3 kg box pitch the hand 9 deg)
    max_lead: 0.005           # the mocap target leads the palm by at most this much (m): bounded push
    open_reach: 0.080         # open: every distal link this far from the hand axis (clears 11 cm objects), m
    distal_splay_deg: 0.0     # open: distal links turned this far outwards from the approach (0: straight, parallel to it)
    close_reach: -0.02        # closing target: the distal links 2 cm past the axis (squeeze), m
    types:                    # finger rotation (deg; 0: fingers face the thumb, 60: tripod) and closing joints
      lateral: {rotation_deg: 0.0, close: proximal}
      tripodal: {rotation_deg: 60.0, close: proximal}
      power: {rotation_deg: 0.0, close: proximal_distal}
      fingertip: {rotation_deg: 0.0, close: proximal}   # the lateral's hand, holding with the fingertips
      two_finger: {rotation_deg: 90.0, close: fingers}  # the two fingers face each other; the thumb stays open
    power_distal_close_deg: 90.0   # power: the distal joints close this much beyond their open angle (60 deg past parallel)
  trial:                      # the thesis's protocol (4.8.2): approach, close, lift 10 cm, hold
    rest_min: 1.5             # s: once per GraspTrial the objects settle (a can or ball resting on a facet's
    rest_max: 4.0             #   edge rocks onto a face within ~1.5 s) for at least rest_min, then until
    rest_speed: 0.001         #   slower than rest_speed (m/s) and rest_spin (rad/s) for 0.1 s, at most
    rest_spin: 0.01           #   rest_max; every trial starts from that state
    settle_time: 0.2          # s, then per trial the hand hangs at G_p before it moves
    approach_speed: 0.10      # m/s along the straight line G_p -> G_f
    dwell_time: 0.2           # s at G_f before closing
    close_time: 1.0           # s, every motor at once from open to the closing target
    grip_time: 0.4            # s, the fingers settle on the object
    lift_height: 0.10         # m
    lift_speed: 0.10          # m/s
    hold_time: 2.0            # s
    success_lift: 0.09        # the object rose at least this much (m) and stays in the hand
    push_distance: 0.01       # pushed: the object moved more than this (m) before the lift ...
    tip_deg: 10.0             # ... or tilted more than this
    knocked_over_deg: 45.0    # knocked over: tilted more than this before the lift
    collision_lag: 0.01       # collided: the palm stopped this far short of G_f (m) ...
    collision_push: 0.03      # ... or the approach moved the object this far (m)
    start_penetration: 0.002  # the open hand at G_p overlaps something deeper than this (m): collided, not run

mission:                      # the autonomous mission (2.4, 2.5, 3.6, 3.7.4, 4.8.2); docs/mission.md
  task: handover              # handover or secure (4.6.6)
  grasp_types: [lateral, power]  # types the mission may use (empty: every type of the gripper); tripodal
                              # grasps from the side knock objects over in MuJoCo (docs/physics.md)
  base_error: [0.15, 5.0]     # m, deg: bound of the base's error after every move (3.7.1)
  max_views: 10               # NBV scans before modelling gives up (the thesis's simulated tin can and
                              # drill: every side seen after 11 views, chapter 3; 6 left 6 of 20 power-only cone missions without a grasp)
  registration: gicp3p        # the modelling loop's registration (docs/modelling.md)
  grasp:                      # overrides of grasp: for the mission (any of its keys; table 4.1
    voxel: 0.015              # bottom, but every yaw: grasping bases are sampled all round the
    search:                   # object; side approaches tilted down by 0 - 30 deg, which lift the
      roll_deg: [0.0, 360.0]  # wrist discs over the table; not top-down: the open fingers reach the
      pitch_deg: {values: [0.0, -15.0, -30.0]}   # table on small objects, docs/physics.md, docs/mission.md)
      yaw_deg: [0.0, 360.0]
  max_grasps: 60              # best grasps (task order) given to the base-pose ranking
  short_height: palm          # m, or palm (the hand's palm width, physics.hand.palm_size): a model whose top is lower than
  short_grasp_types: [fingertip, two_finger]  # this above the table (a side approach centred on it has the palm's lower edge below the
  short_pitch_deg: [-45.0]    # table) is also planned with these types and approach pitches (docs/mission.md "Short objects")
  max_pick_attempts: 6        # Pick attempts before the mission ends
  base_candidates: 5          # ranked base poses tried per Pick attempt (figure 2.5, loop 1)
  rank_collision_free: true   # a base ranks only grasps reached along collision-free states (G_p
                              # and the line's waypoints against the arm planner's W and the table
                              # box; false: IK alone, as 2.9.2 does; docs/mission.md)
  level_closing_deg: 15.0     # grasps whose closing axis leaves the horizontal by more than this go
                              # last in Pick's order: on vertical faces 4 of 5 lifts with the axis
                              # tilted 29 deg slipped in MuJoCo, 3 of 18 level ones (docs/mission.md)
  level_closing_types: all    # all, or pinches: only two-finger types (grasp/pinch.py) are held back
                              # (measured within noise of all: docs/mission.md "Level pinches")
  closure_last: false         # true: grasps the planner found not in force closure (appendix A) go last in
                              # Pick's order and wait for modelling to end (the handover rank ignores it);
                              # measured 77/80 against 78/80 off (docs/mission.md "Choices")
  physics_check: 0            # Pick's first N grasps of every plan run in MuJoCo on the model's hull (the
                              # mission's grasp_check; simulated_mission gives physics.reconstruction_lifts);
                              # those that fail go last and do not pause modelling; 0: off (docs/mission.md)
  remodel_after_lift: true    # after a lift that failed the object model starts over from the next scan: the object
                              # may lie elsewhere (put down, knocked over, pushed by a miss), and the correction
                              # scan against the old model then fails (docs/mission.md, 2026-12-25)
  hand_unknown: true          # the open-hand test (grasp/hand_clearance.py) also counts the object map's
                              # never-observed cells in the hand's path, as obstacle (docs/grasp.md "Unseen space")
  pad_types: [lateral]        # grasps of these types go last in Pick's order when the thumb or either finger
  pad_radius: 0.01            # of the SDH (3.3 cm either side of G along G_x) has fewer than pad_min_points
  pad_min_points: 3           # model points within pad_radius (m) of its line: a finger over the object's
                              # top (docs/mission.md "Choices"); 0: off
  rescan_max_offset: 0.45     # m: correction scan's planar search window (2 x 15 cm + margin)
  rescan_max_yaw_deg: 12.0
  rescan_min_overlap: 0.5     # share of re-scan points within rescan_overlap_radius of the model
  rescan_overlap_radius: 0.01 # m
  rescan_views: 12            # NBV candidates tried as the correction scan's pose from a grasping base,
                              # after the scan's own views below (3.6: the predefined final scan)
  rescan_distances: [0.55, 0.7]      # m from the model's centroid: the correction scan's own views,
  rescan_elevations_deg: [40.0, 25.0]  # nearest first, looking down at it from this elevation
  grasps_per_base: 8          # grasps a base reaches tried for a collision-free arm plan before the
                              # base is rejected (figure 2.5, loop 1)
  bases_per_view: 3           # modelling base poses tried per NBV before the view is excluded (2.9.1)
  views_per_step: 20          # views tried per modelling step before modelling counts as terminated
  disable_distance: 0.02      # m: a grasp this close to a disabled one (same type) stays disabled
  disable_angle_deg: 15.0
  base_disable_distance: 0.10 # m: a base pose this close to a disabled one stays disabled
  scan_turn_s: 0.1            # s: one Velodyne turn (10 Hz)
  correction_moves: 1         # drives to the corrected base pose B_1 (3.6) when the corrected
                              # grasp has no arm plan from where the base stands (0: never, as
                              # 2.5.3 does; docs/mission.md compares both)
  correction_search: 0.25     # m: B_1 not free in W -> the free pose this close to it that reaches the
                              # most corrected grasps (checked ranking; 0: B_1 or give up)
  correction_samples: 40      # base poses drawn within correction_search of B_1 for that search
  table_obstacle: true        # W's table-layer leaves (10 cm: up to 8 cm above the real top) are
  table_reach: 0.5            # freed within this many m of O, and the arm planner avoids a box at the
  table_thickness: 0.05       # segmented table plane instead (its top table_clearance above it, at most
  table_clearance: 0.0        # down to planning.floor_clearance), grown by table_margin on every side;
  table_margin: 0.0           # the line G_p -> G_f is checked too (mission/table.py, docs/mission.md)
  fallback_selector: [frontier, random]  # every CR zero and no usable grasp: model on with these
                              # selectors in turn, each until it has no view left, until max_views
                              # (one name or a list of frontier, random; none: terminate as 3.4.2 does)
  clear_room:                 # Clear Room (2.5.1; mission/clear_room.py, docs/mission.md "Clear Room")
    mode: survey              # survey: the robot's own lidars through the backend; tour: the
                              # simulation-only stand-in (Velodyne turns over the room's free floor, read from the scene)
    clearance: [0.5, 0.3]     # m ahead of / beside and behind the start footprint that the operator keeps
                              # clear: freed once, so the arm can make its first survey motion
    views:                    # wrist sweeps at the start: [azimuth deg (0 ahead, ccw), elevation deg, sensor height m]
      - [0.0, -45.0, 1.2]     # the floor in front and to the sides, from above
      - [45.0, -45.0, 1.2]
      - [-45.0, -45.0, 1.2]
      - [90.0, -40.0, 1.2]
      - [-90.0, -40.0, 1.2]
      - [90.0, 0.0, 1.2]      # level beside the robot: the band the Velodyne's lowest beam passes over
      - [-90.0, 0.0, 1.2]
      - [60.0, 0.0, 0.45]     # level and low: the fan passes under table tops (as far as the walls)
      - [-60.0, 0.0, 0.45]
    stop_views:               # at exploration stops: the high ones only (a low arm next to furniture,
      - [0.0, -45.0, 1.2]     # with up to 15 cm of base error, touched a table in 1 of 6 trial missions)
      - [45.0, -45.0, 1.2]
      - [-45.0, -45.0, 1.2]
      - [90.0, -40.0, 1.2]
      - [-90.0, -40.0, 1.2]
    stops: 3                  # exploration drives at most (survey at each)
    stop_radius: [1.4, 2.2]   # m: stops are drawn facing O this far from its centre (outside Pick's annulus,
                              # so that the arm's survey motions keep away from the table despite the base error)
    sight: 1.5                # m: a stop is worth the poses of Pick's annulus not yet free this close to it
    eye_forward: [0.6, 0.45, 0.3]   # m ahead of the shoulder (B frame): survey sensor positions tried
    eye_lateral: [0.0, 0.2, -0.2]   # m to the side, for each view (the first IK-reachable one is used)
    eye_rolls_deg: [0.0, 90.0, -90.0, 180.0]  # rolls of the sweep's fan about the view axis, tried in turn
    ik_attempts: 4            # IK attempts per candidate sensor pose (36 candidates a view: few each)
    stop_spacing: 0.75        # m: exploration stops closer than this to a surveyed one are not considered
    stop_samples: 200         # candidate stop poses drawn per exploration step
    tour_spacing: 1.0         # tour: grid spacing (m) of the Velodyne positions over the free floor,
    tour_clearance: 0.5       # their clearance (m) from the scene's furniture,
    tour_turns: 2             # and Velodyne turns taken at each

sim_robot:                    # the simulated robot only (taskgrasp.sim.robot; docs/mission.md "The simulated robot")
  link_radius: 0.05           # m: capsules around the arm links checked against the true scene
  path_step_deg: 2.0          # joint step between states checked against the true scene
  others_push: 0.01           # m: another object moved more than this is a collision
  correction_error: [0.04, 5.0]   # m, deg: error bound of the short move to a corrected base pose
                              # (3.6; 3.7.1's grasping tolerance); every other move's is mission.base_error
  drive_contacts: count       # a planned drive that touches the true scene: count (log it, drive on),
                              # fail (a collision), off
  drive_step: 0.05            # m between the poses of a drive's true path probed for contacts ...
  drive_yaw_step_deg: 3.0     # ... and deg
  body_line_spacing: 0.04     # m between the probe lines across the footprint: thinner than a table leg (5 cm)
  end_draws: 8                # end-pose errors drawn clear of the true scene before the error's bound is halved
  faults: []                  # injected once each: bad_registration, blocked_navigation, arm_abort,
                              # slipped_lift
  bad_scan_yaw_deg: 30.0      # bad_registration: the wrist encoder reads this much yaw ...
  bad_scan_shift: 0.25        # ... and the scan is shifted this far (m, along the base's y axis)
  fault_grip_scale: 0.05      # slipped_lift: the fingers' torque limits scaled by this for one lift

localisation:                 # base localisation at every stop (issue 19; docs/localisation.md)
  enabled: true               # off: the robot keeps believing it reached its goal
  object_prior: true          # the modelling loop keeps a trusted localisation's pose when the object
                              # registration is untrusted or less informed (docs/registration.md)
  lidars: [velodyne, sick]    # the scans matched: the Velodyne turn, the base SICK's (when the backend has one)
  map_min_probability: 0.75   # W leaves at or above this (hit at least once: above initial_occupancy) are the map
  min_height: 0.10            # the floor says nothing about x, y, yaw
  max_height: 2.30            # below the walls' top (2.5 m)
  source_leaf: 0.05           # the scan is thinned to this voxel leaf, m
  coarse: true                # the correlative search before ICP
  max_offset: 0.25            # x / y half-window, m: covers mission.base_error (0.15 m) with margin
  max_yaw_deg: 7.0            # covers the 5 deg of mission.base_error
  grid_cell: 0.02             # likelihood grid cell and offset step, m
  yaw_step_deg: 0.5
  sigma: 0.05                 # likelihood Gaussian about a map leaf centre, m (half W's leaf)
  normals_k: 12               # neighbours of a map leaf's normal
  max_correspondence: 0.30    # first ICP stage, m (halved per stage)
  min_correspondence: 0.10    # last ICP stage, m: one W leaf
  max_iterations: 30          # per stage
  transformation_epsilon: 1.0e-8
  inlier_distance: 0.05       # point-to-plane distance of an inlier, m (half W's leaf)
  min_points: 100             # fewer matched scan points: not trusted
  min_inlier_fraction: 0.4    # inliers / scan points in the band
  min_information: 0.02       # smallest per-inlier information eigenvalue in (x, y, yaw * 1 m)
