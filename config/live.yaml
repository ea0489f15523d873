# evigrid configuration: live. Every key is optional; an absent key keeps its default.
# Unknown keys are errors (a misspelt key never silently keeps a default), and so is a key written twice.
# On the command line, --set KEY=VALUE gives one key another value for a run (--set laser.lambda=0.8;
# repeatable; OUT/run.yaml lists them).

general:
  # Log level: trace, debug, info, warn, error or off. --log-level overrides it.
  log_level: info
  # Worker threads for the flow graph and parallel loops; 0 uses every core. --threads overrides it.
  threads: 0

can:
  # SocketCAN interface carrying vehicle odometry and the LD-MRS CAN frames (evigrid run/record).
  interface: can0
  # Count and log LD-MRS error/warning frames (base id + 0xF) by name.
  decode_ldmrs: true
  # LD-MRS CAN base id (scanner parameter 0x1010, at most 0x7F0).
  ldmrs_base_id: 0x500
  # Forward the decoded odometry to the scanner as its ego-motion input frames 0x303 / 0x306.
  send_ego_motion: false
  # Minimum interval between two ego-motion transmissions [s].
  ego_motion_min_interval_s: 0.02
  odometry:
    # Decode vehicle speed and yaw rate from the signals below.
    enabled: true
    # false: odometry carries speed only, yaw rate 0.
    use_yaw_rate: true
    # Each signal: id (hex allowed), extended (29-bit id), start_byte (0-based), length_bytes (1-8),
    # byte_order (big = Motorola, little = Intel), signed, value = raw * scale + offset.
    # Defaults: the LD-MRS ego-motion input frames, which a vehicle gateway sends for the scanner.
    speed:            # [m/s], forward positive
      id: 0x303
      extended: false
      start_byte: 1
      length_bytes: 2
      byte_order: big
      signed: true
      scale: 0.01
      offset: 0.0
    yaw_rate:         # [rad/s]
      id: 0x306
      extended: false
      start_byte: 1
      length_bytes: 2
      byte_order: big
      signed: true
      scale: 0.0001
      offset: 0.0

eval:
  # evigrid eval: a map cell is predicted occupied when m(O) is at least this.
  occupied_threshold: 0.5
  # A map cell counts as observed when m(Omega) is below this: only for the fused map's coverage
  # (fused_observed_cells); every cell a simulated sensor observed is scored either way.
  observed_threshold: 0.99
  # A prediction matches the truth within this distance [m].
  tolerance_m: 0.5

camera:
  # GigE Vision stereo head read through Aravis (evigrid run / evigrid record --camera LEFT,RIGHT).
  # two_cameras: a left and a right device paired by device timestamp; side_by_side: one device
  # whose frames hold the left image then the right image.
  layout: two_cameras
  # Devices: an Aravis device id (Vendor-Model-Serial), a serial number or an IP address.
  # Empty: no camera configured (--camera sets both).
  left: ""
  # Right device (two_cameras only; must stay empty for side_by_side).
  right: ""
  # GenICam PixelFormat: Mono8, BayerGB8 (RobotCar XB3), BayerGR8, BayerRG8 or BayerBG8.
  pixel_format: BayerGB8
  # Sensor region (OffsetX, OffsetY, Width, Height) [px]; width_px = height_px = 0 keeps the
  # camera's. For side_by_side the region is the whole frame (both images; even width).
  region:
    x_px: 0
    y_px: 0
    width_px: 0
    height_px: 0
  # AcquisitionFrameRate [Hz] (free running), or the software trigger rate; 0 keeps the camera's.
  frame_rate_hz: 16.0
  # ExposureTime [us]; 0 keeps the camera's (e.g. its auto exposure).
  exposure_us: 0
  # Gain [dB]; -1 keeps the camera's.
  gain_db: -1
  # off: free running; software: the driver triggers both cameras at frame_rate_hz; or a
  # hardware trigger source name such as Line0 (TriggerMode On, TriggerSource <name>).
  trigger: "off"
  # Buffers allocated per camera at start-up and recycled (no allocation per frame).
  stream_buffers: 8
  # Left and right frames pair when their device timestamps differ by at most this [us]; the
  # two device clocks must be synchronised (stereo head, PTP or a shared trigger).
  pair_tolerance_us: 5000
  # A camera delivering nothing for this long is considered lost and reopened [ms].
  frame_timeout_ms: 2000
  # Reopen backoff: first wait, doubled per failed attempt up to the maximum [ms].
  reopen_initial_ms: 200
  reopen_max_ms: 5000
  # Ask the camera to resend lost GVSP packets (frames still incomplete are dropped and counted).
  packet_resend: true

pipeline:
  # Slot pools per stream, allocated at start-up: frames alive at once (being filled, queued, in
  # the graph). Replay blocks the reader when a pool is empty; live drops the oldest frame.
  laser_slots: 8
  stereo_slots: 6
  ins_slots: 256
  odometry_slots: 256
  # Frame units in the flow graph at once (a pool the pump takes from); each holds four local grids.
  max_in_flight: 4
  # Point capacity reserved per laser slot (an LD-MRS scan has at most ~11000 echoes).
  laser_max_points: 16384
  # Image buffers allocated per stereo slot [px] (XB3 wide: 1280 x 960).
  stereo_max_width: 1280
  stereo_max_height: 960
  # Frames processed at once by the parallel stages (0: unlimited).
  stereo_concurrency: 2
  laser_concurrency: 2
  fusion_concurrency: 2
  # A laser scan and a stereo pair closer in time than this (and mutually nearest) are fused as
  # a pair, FG = LG (+) SG', in the stereo frame's time [ms]; others are merged alone. Nothing waits
  # for a partner: a frame pairs only with one that arrived before its own pose was known.
  pair_tolerance_ms: 25.0
  # Live: unprocessed frames a stream may hold before the oldest is dropped (and counted).
  live_max_pending: 2

stereo:
  camera:
    # Rectified camera at the INPUT resolution (XB3 wide pair, stereo_wide_left model).
    width: 1280            # [px]
    height: 960            # [px]
    f_px: 983.044006       # focal length, fx = fy after rectification [px]
    cx_px: 643.646973      # principal point [px]
    cy_px: 493.378998      # [px]
    baseline_m: 0.239983   # left to right camera, right camera at +y [m]
    # Nominal mounting over flat ground: the fallback ground line when none is fitted, and the
    # centre of the plausibility window of a fitted line.
    nominal_height_m: 1.8  # camera above the road [m]
    nominal_pitch_rad: 0.0 # optical axis below the horizon, + = down [rad]
    # Left camera -> vehicle frame, x y z roll pitch yaw [m, rad]; zeros: the vehicle frame is the
    # stereo camera frame (RobotCar's stereo.txt).
    extrinsics: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  image:
    # Bayer pattern: auto (as the frame says), mono, gbrg (RobotCar), grbg, rggb or bggr.
    bayer_pattern: auto
    # none: images already rectified (the simulator's); maps: remap with the maps of
    # `calibration` (live cameras) or of lut_left/lut_right (or, in replay, the log's own LUTs).
    rectification: none
    # RobotCar distortion LUTs (models/<name>_distortion_lut.bin) used when rectification: maps:
    # both or neither, each of 2 x width x height float64 (checked at start-up); a relative path
    # is relative to this file's folder.
    lut_left: ""
    lut_right: ""
    # Live cameras: an OpenCV FileStorage stereo calibration (.yaml/.yml, .xml or .json; a
    # relative path is relative to this file's folder) with image_width, image_height (must
    # equal camera.width/height), K1, D1, K2, D2 (camera matrices, distortion; M1/M2 accepted),
    # R, T (right camera from left: X_right = R X_left + T, T in m). With rectification: maps
    # the maps are built from it once at start-up (cv::stereoRectify, zero-disparity principal
    # points) and the rectified f, principal point and baseline replace camera.f_px, cx_px,
    # cy_px and baseline_m. Empty: none. Not together with lut_left/lut_right.
    calibration: ""
    # Processing scale: 0.5 turns 1280x960 into 640x480, the seed's half resolution. The pixel
    # values below are in processing pixels: scale them with this.
    scale: 0.5
  disparity:
    # bm (the seed's block matching: evigrid's own matcher, the disparities of OpenCV StereoBM
    # without its per-frame allocations), opencv_bm (cv::StereoBM itself) or sgbm (StereoSGBM,
    # denser, ~2.5x slower).
    matcher: bm
    num_disparities: 32    # multiple of 16; 32 at 640x480 sees from 3.7 m [px]
    block_size: 15         # BM block, odd >= 5 (the seed's 15) [px]
    sgbm_block_size: 5     # SGBM block, odd [px]
    uniqueness_ratio: 10   # [%] margin of the best match over the second
    texture_threshold: 10  # BM: blocks with less texture are invalid
    speckle_window: 100    # speckle filter region [px], 0 off
    speckle_range: 2       # disparity variation within a speckle [px]
    prefilter_cap: 31      # 1..63
    sgbm_p1: 0             # SGBM smoothness penalties; 0: 8*bs^2 and 32*bs^2
    sgbm_p2: 0
    sgbm_3way: true        # SGBM 3-way mode (faster)
  model:
    min_texture_stddev: 2.0   # left image grey-level std dev below this: frame skipped (no texture)
    min_valid_fraction: 0.01  # fewer valid disparities than this fraction: frame skipped
    roi_top_frac: 0.0         # rows used, as fractions of the height (top kept for gates and doors)
    roi_bottom_frac: 0.78125  # the seed's row 750 of 960
    vdisp_min_count: 8        # V-disparity cells with fewer pixels do not vote for the ground [px]
    ransac_iterations: 200    # ground-line hypotheses
    ransac_tolerance_px: 1.0  # a row supports the line within this disparity [px]
    ransac_seed: 12345        # fixed: the same frame gives the same line
    min_inlier_frac: 0.25     # of the matchable ground rows, else the nominal line
    max_height_dev_m: 0.6     # fitted camera height within this of nominal_height_m, else nominal
    max_pitch_dev_rad: 0.08   # fitted pitch within this of nominal_pitch_rad, else nominal
    min_height_m: 0.25        # obstacle pixels at least this far above the ground [m]
    max_height_m: 3.5         # and at most this (overhead structure ignored) [m]
    udisp_min_disparity: 5    # U-disparity over d in [5, 25] (the seed's) [px]
    udisp_max_disparity: 25
    udisp_min_count: 11       # cells with more than 10 pixels kept (the seed's)
    # Adjacent disparity bins of one image column whose mean disparities lie closer than this are
    # one U-disparity cell at their joint mean, kept by their joint count (0: the seed's, every bin
    # on its own). One surface's pixels straddling a bin boundary otherwise make two cells, each
    # biased about 0.2 px away from it: 2 m at 34 m, so far surfaces got their evidence only from
    # where a bin held them whole. Its halves lie ~0.4 px apart, two surfaces in adjacent bins ~1 px
    # (README "Evaluation" measures it on the default drive). [px]
    udisp_merge_px: 0.5
    sigma_u_px: 20.0          # matching error along u (the seed's) [px]
    sigma_d_px: 0.5           # matching error in disparity (the seed's) [px]
    window_forward_cells: 7   # Gaussian spread window, odd (the seed's 5 x 7) [cells]
    window_lateral_cells: 5
    alpha_a: 0.3              # m(O) = confidence * tanh(alpha_a * C_total) (the seed's 0.3)
    confidence: 0.7           # camera confidence (the seed's 0.7)
    max_range_m: 40.0         # no stereo evidence beyond [m]
    # Laser free evidence vouches only for the scan planes (sensor_fusion.hpp): obstacle pixels
    # outside the heights the LD-MRS layers sweep (derived from extrinsics/ldmrs.txt, the layers in
    # laser.layer_mask and the nominal camera mounting) mark their cells hidden from the laser when
    # at most hidden_max_in_band_frac of the cell's evidence is in band; there the laser's free
    # mass is discounted instead of cancelling the stereo's (an open door, a raised barrier).
    laser_band: true
    hidden_max_in_band_frac: 0.2
    # Pixels under the band (low obstacles far ahead that the rising planes pass over) hidden too.
    # false lets the laser's free rays clear them: fewer stereo ghosts far ahead (default drive:
    # precision 64.4 -> 66.3 %, moving-object cells ending FO 43 -> 19) but less of the real low
    # structure kept (static cells ending FO 78.1 -> 72.6 %).
    hidden_below_band: true
    # Camera free space (beyond the seed, whose stereo m(F) is 0): each pixel's ray frees what it
    # crossed in front of its own depth, as much as the share of the obstacle heights
    # [min_height_m, max_height_m] the column's lowest ray there leaves seen (a road cell: all of
    # them; a pavement cell behind a parked car: those above the roof). m(F) = free_confidence x
    # share, combined with the cell's m(O) by Dempster's rule (stereo_model.hpp). README "Camera
    # free space (option)" measures it on the default drive.
    free_space: false
    free_confidence: 0.7   # m(F) of a cell seen through at every obstacle height
    free_margin_px: 0.5     # a ray frees what lies this much disparity in front of its pixel [px]
    free_min_rays: 3       # pixels of a column beyond a point before it counts as crossed
    # Two options against evidence in front of a surface (README "Camera see-through and peak
    # spread (options)", which measures them on the default drive): peak_spread puts each
    # U-disparity cell's conf x tanh(alpha_a x pixels) in the window's peak cell and that times the
    # Gaussian's ratio to its peak elsewhere (the seed spreads the pixel count, so a cell 2 sigma in
    # front of a tall facade still saturates); see_through_slices N > 0 cuts the obstacle heights
    # into N slices and multiplies a cell's m(O) by the share of its evidence, slice by slice, that
    # the same frame's rays at that height did not pass through to a farther pixel (0: off); a ray
    # passes a point see_through_margin_px of disparity and one grid cell short of its pixel.
    peak_spread: false
    see_through_slices: 0
    see_through_margin_px: 0.1

grid:
  # Local grid in the vehicle frame (x forward, y right), shared by the laser, stereo and fused
  # grids: cell side [m] and extents [m]. The default covers the 85° laser fan and the 66° camera
  # to 50 m ahead and a street's width each side (150 x 125 cells at 0.4 m).
  resolution_m: 0.4
  x_min_m: -10.0
  x_max_m: 50.0
  y_min_m: -25.0
  y_max_m: 25.0
  # Global map tiles: cells per tile side (the map uses the local resolution); memory grows by
  # one tile of 3 layers (~56 bytes per cell) where the vehicle first observes something.
  tile_cells: 128

laser:
  # Laser confidence lambda: impacted cells m(O) = lambda, crossed cells m(F) = lambda (seed: 0.7).
  lambda: 0.7
  # LD-MRS layers used, 0 lowest ... 3: one layer emulates a 2D scanner as the paper does.
  layers: [0, 1, 2, 3]
  # Echoes closer than min_range_m are dropped [m]; beyond max_range_m an echo makes no
  # occupied cell and, with clear_to_max_range, still clears its ray up to max_range_m.
  min_range_m: 0.5
  max_range_m: 50.0
  clear_to_max_range: true
  # Echoes flagged by the scanner (live LD-MRS only; RobotCar logs carry no flags).
  reject_ground: true
  reject_clutter: true
  reject_dirt: true
  reject_transparent: false
  # Ground plane height in the vehicle frame (z down, origin at the left camera) [m], and the
  # height above it below which an echo counts as a ground hit (0: off) [m].
  ground_z_m: 1.6
  reject_below_height_m: 0.3
  # A ground echo (flag or height) still marks free the cells up to it.
  ground_echoes_clear: true

fusion:
  # Stereo discount alpha_c = clamp(full_confidence_range_m / distance, min_alpha, max_alpha),
  # distance from the camera to the cell on the ground plane [m].
  full_confidence_range_m: 10.0
  min_alpha: 0.0
  max_alpha: 1.0

temporal:
  # After each merge m(F) and m(O) are capped at mass_cap (excess to m(Omega)), so a cell never
  # becomes certain and contrary evidence still shows as conflict. In (0.5, 1].
  mass_cap: 0.99
  # Update conflict K above this re-initialises the cell from the new evidence and reports it as
  # changed (arrived: free before, occupied now; left: the reverse). In [0, 1].
  conflict_threshold: 0.5
  # Local cells with 1 - m(Omega) at most this are not merged (no information).
  min_evidence: 0.001
  # Belief in an obstacle outside the laser band (stereo.model.laser_band) lost per fused merge
  # in which the camera looked at the cell and saw nothing there; while it lasts, laser free
  # evidence in the cell is discounted by it (global_map.hpp). In [0, 1].
  hidden_decay: 0.5
  # A frame that sees an obstacle outside the laser band also discounts the free mass the cell
  # already holds by that frame's hidden mass (the laser's earlier rays vouched for the band only:
  # a parked car whose roof the rising planes passed over from far). false: only later free
  # evidence is discounted. README "Obstacles the laser cannot see" measures it.
  hidden_retracts_free: true
  # How much each further camera frame's occupied evidence counts as new, gamma in [0, 1]: 1 is
  # Dempster's rule over frames (the seed's GG = GG (+) FG: a small mass the matcher puts in the
  # same wrong cell frame after frame becomes certain), 0 the cautious rule (a cell holds what the
  # strongest single frame said; laser scans still accumulate). README "Camera frames are not
  # independent" measures the trade-off on the default drive.
  stereo_independence: 1.0

lifelong:
  # Speed-scaled seconds a cell must be seen occupied (CO) before it is fixed (FO); each occupied
  # observation adds its observed time (max_cell_gap_s) * min(1, speed / reference_speed_mps), so the
  # count stands still at 0 m/s.
  accumulator_s: 1.5
  reference_speed_mps: 3.0
  # Accumulator decrease per observed second of free evidence (a flickering wall edge keeps its
  # count) [1/s].
  accumulator_decay: 1.0
  # Observed seconds of free evidence that release an FO cell back to CF (speed-independent) [s].
  release_s: 0.5
  # Without new information for timeout_s, CF becomes CU and CO becomes U; the timeout clock runs
  # at max(speed factor, timeout_min_rate) [s].
  timeout_s: 3.0
  timeout_min_rate: 0.25
  # Longest slot one update counts on the timeout clock (a gap in the data) [s].
  max_slot_s: 0.5
  # The accumulator, its decay and the FO release count per cell the time since that cell's previous
  # observation, capped here: a cell the fused map holds only in some frame units (one sensor sees
  # it) counts the time it was in view; one back in view after longer counts max_cell_gap_s [s].
  max_cell_gap_s: 0.25
  # Mass the winning hypothesis of a merged cell needs to count as an observation.
  min_mass: 0.5

output:
  # A frame image (OUT/frames/frame_NNNNNN.png) and a video frame every N frame units; 0: none.
  every_n_frames: 5
  # Put the left camera image beside the grids in frame images (true/false).
  side_by_side: true
  # Write OUT/drive.avi (MJPG) of the frame images (true/false).
  video: true
  # Frame rate of the video [frames/s].
  video_fps: 10.0
  # Half side of the life-long map window around the vehicle in frame images [m].
  window_half_extent_m: 30.0
  # Side of each grid panel in a frame image [px].
  panel_px: 240
  # Write OUT/metrics.csv and the metric plots (true/false).
  metrics: true
  # Log time between periodic saves of OUT/map.evigmap [s]; 0: save only at the end.
  map_save_interval_s: 60.0

ldmrs:
  # SICK LD-MRS Ethernet driver (evigrid run / record). The sensor is the TCP server.
  # Address of the scanner (its factory default is 192.168.0.1); `evigrid ldmrs-emulator` serves 127.0.0.1.
  host: 192.168.0.1
  # TCP port of the binary protocol (12002 on the sensor).
  port: 12002
  # Scan frequency [Hz]: 12.5, 25 or 50 (constant resolution 0.25, 0.25, 0.5 deg).
  scan_frequency_hz: 12.5
  # Field of view [deg], DIN 70000 (positive to the left). start > end; start <= 50, end >= -60.
  # Sent as even 1/32-deg ticks (an odd tick value moves one tick inwards: a firmware workaround).
  start_angle_deg: 50.0
  end_angle_deg: -60.0
  # Ask the sensor for error/warning messages (counted and logged by name).
  error_output: true
  # Set the sensor's NTP clock to host time at start-up (the driver maps times either way).
  sync_clock: true
  # Read the beam tilt (0x3302) and upside-down mode (0x1109) at start-up and use them for elevations.
  read_beam_tilt: true
  # Time allowed for the TCP connection [s].
  connect_timeout_s: 2.0
  # Time allowed for each command's reply [s].
  reply_timeout_s: 2.0
  # No scan for this long while measuring means a dead link: reconnect [s]. 0 disables.
  data_timeout_s: 2.0
  # Reconnect backoff: first wait, doubling up to the maximum [s].
  backoff_initial_s: 0.1
  backoff_max_s: 5.0
  # Scanner-to-host clock offset: minimum over this many scans (jitter only adds delay).
  time_window_scans: 50
  # An offset change larger than this is a clock jump and restarts the estimate [s].
  clock_jump_s: 0.5
  mounting:
    # Transform points out of the scanner frame with this pose (x fwd, y right, z down; [m], [rad]).
    # false: points stay in the scanner frame (the pipeline applies the extrinsics).
    enabled: false
    x_m: 0.0
    y_m: 0.0
    z_m: 0.0
    roll_rad: 0.0
    pitch_rad: 0.0
    yaw_rad: 0.0

record:
  # evigrid record: stop after this long [s]; 0 records until SIGINT/SIGTERM. --duration overrides it.
  duration_s: 0
  # Record the LD-MRS configured in section ldmrs. --ldmrs HOST[:PORT] overrides the address.
  ldmrs: true
  # Record every frame of the CAN bus of section can (can.interface) to can/candump.log in the log
  # folder, which `evigrid replay` decodes into odometry (replay.odometry_from_can). --can IFACE
  # overrides the interface.
  can: false
