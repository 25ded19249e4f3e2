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

perception:
  normals_k: 16               # neighbours of the PCA normal estimate
  voxel_leaf: 0.004           # appendix B: leaf_x/y/z
  outlier_k: 12               # appendix B: meank
  outlier_std: 2.0            # appendix B: std_thresh
  table:
    distance_threshold: 0.02  # ~3 sigma of the Hokuyo's vertical noise on the table at 1.2 m
    max_iterations: 1000
    max_tilt_deg: 15.0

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
  types: []                   # grasp types to plan; empty: every type of the gripper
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
  quality_limit: 200          # at most this many distinct contact sets, best first (0: all)
  friction: 0.8               # mu of the friction cones (appendix A)
  cone_edges: 6               # 6 edges: the pyramid keeps >= cos(30 deg) of the cone
  patch_radius: 0.01          # finger patch radius, m (0: point contacts)
  patch_points: 3
  task: none                  # none, handover or secure (4.6.6)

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
