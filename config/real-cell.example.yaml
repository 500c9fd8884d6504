# An example real cell: a KUKA KR C4 over RSI on a NIC of its own, a scanCONTROL 29xx-100 over
# GigE Vision (driver llt, through Aravis), a GigE Vision camera (driver aravis) and a Modbus TCP
# fieldbus coupler (WAGO 750) for the vacuum gripper. docs/config.md documents every key; every key
# is required. `pelletctl check-config FILE` checks a copy before `pelletcelld --config FILE`.
#
# Nothing here was measured on a real cell. Lines marked SITE must be measured or confirmed there;
# lines marked UNVERIFIED hold values our reference does not give (docs/llt-driver.md "What a real
# sensor still needs"): they are left unwritten (-1, "") until confirmed on the sensor.
# The geometry (bin, tubes, mount, poses) is the simulated cell's and stands for your own.
# Network used below (one subnet per device link, each on its own NIC):
#   robot   192.168.1.0/24   this PC 192.168.1.2, KR C4 KLI 192.168.1.1
#   scanner 192.168.10.0/24  this PC 192.168.10.2, scanCONTROL 192.168.10.20 (MTU 9000)
#   camera  192.168.11.0/24  this PC 192.168.11.2, camera 192.168.11.20 (MTU 9000)
#   I/O     192.168.2.0/24   coupler 192.168.2.30

pellet:
  diameter: 12.0                # SITE: measure the pellets
  length: 16.0

# Inner box of the bin in the robot base frame; the scanner sweeps along x.
bin:                            # SITE: touch up the inner walls and floor with the robot
  x_min: 440
  x_max: 560
  y_min: -40
  y_max: 40
  floor_z: 100
  wall_height: 60
  floor_removal: 0.5

tubes:                          # SITE: touch up each tube mouth with the robot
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
  points_per_profile: 1280      # 160, 320, 640 or 1280 on a 29xx
  profile_rate_hz: 500
  exposure_us: 500              # SITE: set for the pellet surface (no saturation, no dropouts)
  z_min: 190                    # the 29xx-100's measuring range (reference)
  z_max: 290
  fan_half_angle: 11.3
  detector_p_sensor: {x: 0, y: 90, z: 0}
  max_incidence: 80
  noise_sigma: 0.012
  outlier_probability: 0.0005
  clock_drift_ppm: 0            # simulation only
  clock_offset_s: 0             # simulation only
  # SITE: the mount from the sphere calibration (pelletctl calibrate-scanner, docs/calibration.md).
  T_flange_sensor: {x: 0, y: 0, z: 60, a: 90, b: 0, c: 0}
  max_mount_deviation: 0.02
  driver: llt                   # a real scanCONTROL over GigE Vision (needs a build with Aravis)
  address: 192.168.10.20        # SITE: the sensor's IPv4 address (arv-tool-0.8 lists it)
  port: 32001                   # unused by llt
  time_offset_ms: 0             # SITE: from a timing calibration (pose vs shutter lag), not measured yet
  llt:
    expected_vendor: MICRO-EPSILON   # UNVERIFIED: what the sensor reports; "" accepts any device
    # Profile transfer: partial_xz (4 bytes a point) is what the driver decodes per GVSP buffer;
    # container (many profiles in one Mono16 image) needs the rearrangement value and field order
    # confirmed first.
    transfer_mode: partial_xz
    reflection: 0                    # full mode only: which of the 4 reflections
    transmission_feature: TransmissionType
    transmission_value: ""           # UNVERIFIED: the TransmissionType value per mode; "" = not written
    trigger_value: -1                # UNVERIFIED: raw trigger register value; -1 = not written (internal)
    laser_power_value: -1            # UNVERIFIED: raw laser power value; -1 = not written
    rearrangement_value: -1          # UNVERIFIED: container layout bits; -1 = not written
    # UNVERIFIED: container field order and byte order (used in container mode only).
    container: {fields: [x, z], byte_order: big_endian, profiles_per_container: 32}
    packet_size: 8000                # SITE: with MTU 9000 on the scanner NIC; 0 = the device's
    heartbeat_timeout_ms: 3000       # GigE Vision heartbeat; 0 = the device's
    stream_timeout_ms: 1000          # no buffer for 1 s while acquiring (internal trigger): reconnect
    aravis_buffers: 8
    pool_buffers: 64                 # 128 ms of profiles at 500 Hz if decoding stalls
    # Register addresses from the reference (not yet tried on a sensor); rearrangement: UNVERIFIED,
    # 0 = not written. Heartbeat: the GigE Vision bootstrap register.
    registers: {exposure: 0xf0f0081c, idle: 0xf0f00800, trigger: 0xf0f00830, laser_power: 0xf0f00824, rearrangement: 0, heartbeat_timeout: 0x938}

robot:
  # This PC's address on the robot NIC: the KR C4's ETHERNET config (pelletctl rsi-config) sends
  # to it. A NIC of its own: any other traffic on it costs late replies.
  rsi_listen_address: 192.168.1.2
  rsi_port: 49152               # SITE: as in the controller's ETHERNET config
  sentype: ImFree
  cycle_ms: 4                   # 4 (#IPO_FAST) or 12 (#IPO)
  link_lost_cycles: 25          # 100 ms: a dedicated PC, not a shared VM (the sim cell uses 50)
  rsi_timeout_cycles: 100
  corrections: absolute
  rsi_standby_reply: false      # docs/rsi.md "Standby reply"
  rsi_cpu: -1                   # SITE: an isolated CPU for the RSI thread; -1 = not pinned (docs/rsi.md "Pinning")
  rsi_standby_cpu: -1           # another CPU than rsi_cpu; -1 = not pinned
  rsi_spin_us: 0                # busy-poll around the due telegram; 0 = off
  rsi_standby_after_us: 2000
  max_speed_mm_s: 250           # SITE: within the cell's safety configuration
  max_accel_mm_s2: 1000
  max_jerk_mm_s3: 10000
  max_angular_speed_deg_s: 45
  max_angular_accel_deg_s2: 180
  max_angular_jerk_deg_s3: 1800
  max_step: 2.0
  max_correction: 800
  max_correction_angle: 100
  workspace: {x_min: 300, x_max: 800, y_min: -300, y_max: 300, z_min: 100, z_max: 700}  # SITE
  home: {x: 500, y: 0, z: 500, a: 0, b: 0, c: 180}       # SITE: taught on the pendant
  rsi_start: {x: 500, y: 0, z: 500, a: 0, b: 0, c: 180}  # SITE: where the KRL program starts RSI
  telegram:                     # SITE: the names of the controller's ETHERNET config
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
    axis_correction: ""
    stop: Stop
    message: EStr
    digital_inputs: []

gripper:
  address: 192.168.2.30         # SITE: the coupler's address
  port: 502                     # Modbus TCP's port on a real coupler
  unit_id: 1
  timeout_ms: 500
  tool: vacuum
  coils: {vacuum_on: 0, blow_off: 1, open: 2, close: 3}              # SITE: the coupler's wiring
  discrete_inputs: {vacuum_ok: 0, part_present: 1, open_reached: 2, closed_reached: 3, tube_mouth: [4, 5, 6, 7, 8, 9]}
  input_registers: {vacuum_mbar: 0}
  vacuum_ok_mbar: 600           # SITE: what holds a pellet with this cup
  cup_diameter: 8
  cup_max_tilt: 30
  tool_radius: 4                # SITE: the real tool body
  tool_length: 80
  # WAGO 750: watchdog time register 0x1000 (4096), 100 ms a count (SITE: the coupler's manual):
  # the valve falls to its safe state 1 s after the controller goes silent.
  watchdog: {register: 4096, time_ms: 1000, unit_ms: 100}
  T_flange_tcp: {x: 80, y: 0, z: 150, a: 0, b: 0, c: 0}              # SITE: TCP calibration (not built)

camera:
  enabled: true
  width_px: 1280                # SITE: the camera's sensor
  height_px: 1024
  fx_px: 1400                   # SITE: camera calibration (pelletctl calibrate-camera, docs/calibration.md)
  fy_px: 1400
  cx_px: 640
  cy_px: 512
  T_base_camera: {x: 500, y: 0, z: 900, a: 0, b: 0, c: 180}
  driver: aravis                # GigE Vision (needs a build with Aravis)
  address: 192.168.11.20        # SITE: the camera's IP address or Aravis device id
  port: 32002                   # unused by aravis
  replay_dir: ""
  exposure_us: 2000             # SITE
  frame_rate_hz: 5              # unused by aravis
  timeout_ms: 2000

classification:
  standing_max_tilt: 15
  lying_min_tilt: 75

picking:
  scan_speed_mm_s: 100
  approach_distance: 30
  approach_speed_mm_s: 50
  transfer_height: 300          # SITE: above the walls and everything in the cell
  tube_release_height: 5
  tube_pass_timeout_ms: 500
  vacuum_timeout_ms: 400        # SITE: how long the vacuum takes to build up
  max_attempts: 3
  retry_shift: 1.5
  max_recovery_scans: 2
  max_picks_per_scan: 0
  scan_passes: [0, 2]
  infer_empty: true
  turned_after_batch: true
  turned_in_plan: true

daemon:
  state_dir: /var/lib/pelletcell
  socket: /run/pelletcell/pelletcelld.sock
  socket_group: pelletcell
  log_level: info
