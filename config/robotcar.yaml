# evigrid configuration: robotcar. Every key is optional; an absent key keeps its default.
# Unknown keys are errors (a misspelt key never silently keeps a default).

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

replay:
  # Folder holding extrinsics/*.txt and models/*.txt (+ *_distortion_lut.bin). Empty: the log folder
  # itself. A log downloaded from the RobotCar site has none: point this at the SDK checkout.
  calibration_dir: ""
  # Pace the replay by the recorded timestamps (x speed) instead of as fast as the pipeline takes it.
  # --realtime overrides it.
  realtime: false
  # With realtime: recorded seconds per wall-clock second (0.001 .. 1000). --speed overrides it.
  speed: 1.0
  # Window: replay from this many seconds after the first stamp of the log. --start overrides it.
  start_s: 0.0
  # ... up to this many seconds after the first stamp; 0: to the end. --end overrides it.
  end_s: 0.0
  # What the stereo PNGs hold: bayer_gbrg (RobotCar), bayer_grbg, bayer_rggb, bayer_bggr or mono.
  stereo_format: bayer_gbrg
  # Consecutive gps/ins.csv rows further apart than this are reported as an INS gap [s].
  ins_gap_warn_s: 0.1

poses:
  # Two INS fixes further apart than this bound a gap: a frame inside it has no pose and is skipped
  # and counted, never extrapolated [s]. The INS runs at 50 Hz (0.02 s).
  max_gap_s: 0.1
  # Refuse INS rows whose ins_status is not INS_SOLUTION_GOOD.
  require_good_solution: false
