# evigrid configuration: sim. Every key is optional; an absent key keeps its default.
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
