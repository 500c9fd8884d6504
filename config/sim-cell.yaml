# The default simulated cell (docs/config.md documents every key).
# Lengths in mm and angles in degrees unless a key name carries another unit;
# frames are KUKA {x, y, z, a, b, c} with R = Rz(a) * Ry(b) * Rx(c). Every key is required.

pellet:
  diameter: 12.0
  length: 16.0

# Inner box of the bin in the robot base frame; the scanner sweeps along x.
bin:
  x_min: 440
  x_max: 560
  y_min: -40
  y_max: 40
  floor_z: 100
  wall_height: 60
  floor_removal: 0.5

tubes:
  inner_diameter: 12.6
  capacity: 20
  mouths:
    - {x: 700, y: -60, z: 180}
    - {x: 700, y: -36, z: 180}
    - {x: 700, y: -12, z: 180}
    - {x: 700, y: 12, z: 180}
    - {x: 700, y: 36, z: 180}
    - {x: 700, y: 60, z: 180}

scanner:
  model: scanCONTROL 29xx-100
  points_per_profile: 1280
  profile_rate_hz: 500
  exposure_us: 500
  z_min: 190                    # measuring range along the sensor z axis (away from the sensor)
  z_max: 290
  fan_half_angle: 11.3          # about 100 mm of line at z = 250
  detector_p_sensor: {x: 0, y: 90, z: 0}   # triangulation baseline along y = scan direction
  max_incidence: 80
  noise_sigma: 0.012
  outlier_probability: 0.0005
  clock_drift_ppm: 20           # simulation only
  clock_offset_s: 37.5          # simulation only
  # a = 90: the laser line (sensor x) spans the 80 mm y side of the bin; the sweep (sensor y) runs along x.
  T_flange_sensor: {x: 0, y: 0, z: 60, a: 90, b: 0, c: 0}
  max_mount_deviation: 0.02
  driver: sim                   # sim (the profile stream of pelletcell-sim), replay, llt
  address: 127.0.0.1            # profile source (sim: the pelletcell-sim process)
  port: 32001
  time_offset_ms: -2.5          # measured on the simulated cell (docs/cell-devices.md)
  # The real scanCONTROL driver (driver: llt; docs/llt-driver.md), unused by sim and replay; the
  # defaults of cell_config.h. Raw values -1 and strings "" are not written (the sensor keeps its own).
  llt:
    expected_vendor: MICRO-EPSILON   # case-insensitive part of the GenICam vendor name; "" = any
    transfer_mode: partial_xz        # partial_xz, full or container
    reflection: 0                    # full mode: which of the 4 reflections
    transmission_feature: TransmissionType
    transmission_value: ""
    trigger_value: -1
    laser_power_value: -1
    rearrangement_value: -1
    container: {fields: [x, z], byte_order: big_endian, profiles_per_container: 32}
    packet_size: 0                   # GevSCPSPacketSize; 0 = as the device has it
    heartbeat_timeout_ms: 0          # 0 = as the device has it
    stream_timeout_ms: 0             # 0 = off (an external trigger may pause)
    aravis_buffers: 8
    pool_buffers: 32
    # GigE Vision addresses, 0 = not written
    registers: {exposure: 0xf0f0081c, idle: 0xf0f00800, trigger: 0xf0f00830, laser_power: 0xf0f00824, rearrangement: 0, heartbeat_timeout: 0x938}

robot:
  rsi_listen_address: 127.0.0.1
  rsi_port: 49152
  sentype: ImFree
  cycle_ms: 4                   # 4 (#IPO_FAST) or 12 (#IPO)
  link_lost_cycles: 50           # 200 ms: rides out the ~100 ms vCPU stalls of shared VMs, well inside Timeout
  rsi_timeout_cycles: 100
  corrections: absolute         # absolute or relative
  rsi_standby_reply: false      # see docs/rsi.md "Standby reply" and the figures in docs/BENCHMARKS.md
  rsi_cpu: -1                   # CPU of the RSI thread; -1 = not pinned (docs/rsi.md "Pinning")
  rsi_standby_cpu: -1           # CPU of the standby thread, another than rsi_cpu; -1 = not pinned
  rsi_spin_us: 0                # busy-poll this long before/after the due telegram; 0 = off
  rsi_standby_after_us: 2000    # the standby answers a telegram still unread this long after receipt
  max_speed_mm_s: 250
  max_accel_mm_s2: 1000
  max_jerk_mm_s3: 10000
  max_angular_speed_deg_s: 45
  max_angular_accel_deg_s2: 180
  max_angular_jerk_deg_s3: 1800
  max_step: 2.0                 # per RSI cycle
  max_correction: 800           # from the RSI start pose
  max_correction_angle: 100     # a mantle-picked pellet is turned upright (90 deg) over the tube
  workspace: {x_min: 300, x_max: 800, y_min: -300, y_max: 300, z_min: 100, z_max: 700}
  home: {x: 500, y: 0, z: 500, a: 0, b: 0, c: 180}
  rsi_start: {x: 500, y: 0, z: 500, a: 0, b: 0, c: 180}
  # Element names of the RSI XML, as the ETHERNET config on the controller declares them
  # (`pelletctl rsi-config` writes that config from these). "" = not sent.
  telegram:
    rob_root: Rob
    sen_root: Sen
    actual_pose: RIst
    setpoint_pose: RSol
    actual_axes: AIPos
    setpoint_axes: ASPos
    external_axes: EIPos
    delay: Delay
    ipoc: IPOC
    cart_correction: RKorr
    axis_correction: ""         # e.g. AK or AKorr (A1..A6)
    stop: Stop
    message: EStr
    digital_inputs: []          # e.g. [DiL], at most 8

gripper:
  address: 127.0.0.1
  port: 1502
  unit_id: 1
  timeout_ms: 500
  tool: vacuum                  # vacuum or two_finger
  coils: {vacuum_on: 0, blow_off: 1, open: 2, close: 3}
  # tube_mouth: one light barrier below the mouth of each tube (1 = beam interrupted), tubes.mouths order; [] = none
  discrete_inputs: {vacuum_ok: 0, part_present: 1, open_reached: 2, closed_reached: 3, tube_mouth: [4, 5, 6, 7, 8, 9]}
  input_registers: {vacuum_mbar: 0}
  vacuum_ok_mbar: 600
  cup_diameter: 8
  cup_max_tilt: 30
  # Tool body behind the cup, one value for the tool path check of the planner and the contact of
  # the sim world: a straight suction tube as wide as the cup (a 10 mm body leaves 1-5 of 30 pellets pickable)
  tool_radius: 4
  tool_length: 80
  # Coupler watchdog: register -1 or time_ms 0 leaves it unprogrammed (outputs keep their state).
  watchdog: {register: -1, time_ms: 0, unit_ms: 100}
  # Cup centre on the flange (RSI runs in tool 0: RIst and RKorr are flange poses). Beside the
  # scanner and below it, clear of the laser fan and of the view of the detector.
  T_flange_tcp: {x: 80, y: 0, z: 150, a: 0, b: 0, c: 0}

camera:
  enabled: false
  width_px: 1280
  height_px: 1024
  fx_px: 1400
  fy_px: 1400
  cx_px: 640
  cy_px: 512
  T_base_camera: {x: 500, y: 0, z: 900, a: 0, b: 0, c: 180}
  # Frames from: sim (the camera stream of pelletcell-sim), replay (replay_dir) or aravis.
  driver: sim
  address: 127.0.0.1
  port: 32002
  replay_dir: ""                # replay: directory of .pgm/.png frames
  exposure_us: 2000
  frame_rate_hz: 5              # sim stream rate while a client streams
  timeout_ms: 2000              # connect + one grab

classification:
  standing_max_tilt: 15
  lying_min_tilt: 75

# How the daemon runs the cell: scan, pick, transfer, retries and recovery.
picking:
  scan_speed_mm_s: 100
  approach_distance: 30         # pre-pick pose this far out along the approach direction
  approach_speed_mm_s: 50       # the last stretch to the part and the lift-off
  transfer_height: 300          # cup z for moves between bin and tubes (above walls and pile)
  tube_release_height: 5        # release this far above the tube mouth
  tube_pass_timeout_ms: 500     # the mouth beam must see the pellet pass within this after it left the cup
  vacuum_timeout_ms: 400
  max_attempts: 3               # per pellet and scan, each on a shifted point
  retry_shift: 1.5
  max_recovery_scans: 2         # nothing pickable: rescans before operator attention
  max_picks_per_scan: 0         # 0: the whole batch
  scan_passes: [0, 2]           # sweeps merged into one scan: 0 straight down, 1/2 tilted +-15 deg
  infer_empty: true             # no confirming scan when the scan of the last batch proves the bin empty once picked
  turned_after_batch: true      # wall-blocked pellets the batch did not touch: cup turned on the mantle, same scan
  turned_in_plan: true          # the planner turns the cup on the mantle away from a neighbour or wall over the top line

# The daemon process; its command line overrides these (systemd gives the directories).
daemon:
  state_dir: /var/lib/pelletcell
  socket: /run/pelletcell/pelletcelld.sock
  socket_group: pelletcell
  log_level: info               # trace debug info warn error critical off
