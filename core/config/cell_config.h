#pragma once
// Everything that describes one cell, loaded from one YAML file (see docs/config.md).
// Units: mm, degrees, seconds unless a name says otherwise. Frames in names: T_flange_sensor.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/kuka.h"

namespace pelletcell {

struct PelletSpec {
  double diameter_mm = 12.0;
  double length_mm = 16.0;
};

// Axis-aligned inner box of the bin in the robot base frame.
struct BinSpec {
  double x_min_mm = 0, y_min_mm = 0, x_max_mm = 0, y_max_mm = 0;
  double floor_z_mm = 0;
  double wall_height_mm = 0;
  double floor_removal_mm = 0.5;  // points below floor + this are the floor (seed report: 0.5)
};

struct TubeRackSpec {
  std::vector<Eigen::Vector3d> mouths_base_mm;  // centre of each tube's mouth, base frame
  double inner_diameter_mm = 0;
  int capacity = 0;  // pellets per tube
};

// scanner.llt: settings of the real scanCONTROL driver (driver "llt", hal/llt_scanner,
// docs/llt-driver.md); the sim and replay sources ignore them. Where our reference gives no value
// (unverified) the sensor keeps its own unless one is set: -1 / "" = not written.
struct LltContainerSpec {
  std::vector<std::string> fields{"x", "z"};  // per row, in order: x, z, skip (any other u16 field)
  bool little_endian = false;                 // the fields' byte order (the stamp is big-endian)
  int profiles_per_container = 32;            // image height: rows per GVSP buffer
};

// GigE Vision register addresses (32-bit, multiple of 4); 0 = not written.
struct LltRegistersSpec {
  std::uint64_t exposure = 0xf0f0081c;
  std::uint64_t idle = 0xf0f00800;
  std::uint64_t trigger = 0xf0f00830;
  std::uint64_t laser_power = 0xf0f00824;
  std::uint64_t rearrangement = 0;
  std::uint64_t heartbeat_timeout = 0x938;
};

struct LltSpec {
  std::string expected_vendor = "MICRO-EPSILON";  // "" = any vendor
  std::string transfer_mode = "partial_xz";       // partial_xz | full | container
  int reflection = 0;                             // full mode: which of the 4 reflections
  std::string transmission_feature = "TransmissionType";
  std::string transmission_value;                 // "" = not written
  std::int64_t trigger_value = -1;                // raw register values; -1 = not written
  std::int64_t laser_power_value = -1;
  std::int64_t rearrangement_value = -1;
  LltContainerSpec container;
  int packet_size = 0;                            // GevSCPSPacketSize bytes; 0 = the device's
  int heartbeat_timeout_ms = 0;                   // 0 = the device's
  double stream_timeout_ms = 0;                   // no buffer this long while acquiring: reconnect; 0 = off
  int aravis_buffers = 8;
  int pool_buffers = 32;
  LltRegistersSpec registers;
};

struct ScannerSpec {
  std::string model = "scanCONTROL 29xx-100";
  int points_per_profile = 1280;
  double profile_rate_hz = 500;
  double exposure_us = 500;
  double z_min_mm = 0, z_max_mm = 0;         // measuring range along the sensor z axis
  double fan_half_angle_deg = 0;             // laser fan in the sensor X-Z plane
  Eigen::Vector3d detector_p_sensor_mm = Eigen::Vector3d::Zero();  // detector position
  double max_incidence_deg = 80;             // grazing-angle dropout beyond this
  double noise_sigma_mm = 0.01;              // along the view ray
  double outlier_probability = 0.0005;       // per point, back reflections
  double clock_drift_ppm = 0;                // sensor clock vs host (simulation only)
  double clock_offset_s = 0;                 // sensor clock at host t = 0 (simulation only)
  KukaFrame T_flange_sensor;                 // scanner mount on the flange
  double max_mount_deviation = 0.02;         // refuse a mount matrix further from orthonormal
  // Where the daemon gets profiles: "sim" (pelletcell-sim's profile stream at address:port),
  // "replay" (a recorded profile file), "llt" (a real scanCONTROL over GigE Vision, through Aravis).
  std::string driver = "sim";
  std::string address = "127.0.0.1";
  std::uint16_t port = 32001;
  // Added to every profile's time before the pose lookup: the lag between the robot's reported
  // pose and the scanner's shutter that a timing calibration measures once per cell.
  double time_offset_ms = 0;
  LltSpec llt;  // driver "llt" only
};

struct WorkspaceBox {
  double x_min_mm = 0, y_min_mm = 0, z_min_mm = 0, x_max_mm = 0, y_max_mm = 0, z_max_mm = 0;
};

// robot.telegram: element names of the RSI XML telegrams, exactly as the controller's ETHERNET
// config declares them (pelletctl rsi-config writes that config from these). The same fields as
// rsi::RsiTelegramNames, which core cannot include; defaults are KUKA's names.
struct RsiTelegramSpec {
  std::string rob_root = "Rob";
  std::string sen_root = "Sen";
  std::string actual_pose = "RIst";
  std::string setpoint_pose = "RSol";
  std::string actual_axes = "AIPos";
  std::string setpoint_axes = "ASPos";
  std::string external_axes = "EIPos";
  std::string delay = "Delay";
  std::string ipoc = "IPOC";
  std::string cart_correction = "RKorr";  // empty: not sent
  std::string axis_correction;            // e.g. "AK"; empty: not sent
  std::string stop = "Stop";              // empty: not sent
  std::string message = "EStr";           // empty: not sent
  std::vector<std::string> digital_inputs;  // e.g. {"DiL"}, at most 8
};

struct RobotSpec {
  std::string rsi_listen_address = "127.0.0.1";
  std::uint16_t rsi_port = 49152;
  std::string sentype = "ImFree";
  int cycle_ms = 4;                    // 4 (#IPO_FAST) or 12 (#IPO)
  int link_lost_cycles = 25;           // no telegram for this many cycles -> link lost
  int rsi_timeout_cycles = 100;        // controller-side Timeout of the ETHERNET object
  bool absolute_corrections = true;    // #ABSOLUTE (true) or #RELATIVE
  bool rsi_standby_reply = false;      // a standby thread answers for a stopped RSI thread (docs/rsi.md)
  // The driver's threads (docs/rsi.md "Pinning"): CPUs -1 = not pinned; the standby's must differ
  // from the RSI thread's when both are pinned, or one stopped CPU stops both.
  int rsi_cpu = -1;
  int rsi_standby_cpu = -1;
  int rsi_spin_us = 0;                 // busy-poll this long around the due telegram; 0: off
  int rsi_standby_after_us = 2000;     // the standby answers a telegram left unread this long
  double max_speed_mm_s = 250;
  double max_accel_mm_s2 = 1000;
  double max_jerk_mm_s3 = 10000;
  double max_angular_speed_deg_s = 45;
  double max_angular_accel_deg_s2 = 180;   // rotation limits of the Cartesian path (motion)
  double max_angular_jerk_deg_s3 = 1800;
  double max_step_mm = 2.0;            // per-cycle correction step limit
  double max_correction_mm = 800;      // total correction from the RSI start pose
  double max_correction_deg = 60;
  WorkspaceBox workspace;
  KukaFrame home;                      // TCP home pose, base frame
  KukaFrame rsi_start;                 // pose at which RSI starts (corrections are relative to it)
  RsiTelegramSpec telegram;
};

struct GripperIoMap {
  std::string address = "127.0.0.1";
  std::uint16_t port = 1502;
  int unit_id = 1;
  double timeout_ms = 500;
  std::string tool = "vacuum";  // "vacuum" or "two_finger"
  int coil_vacuum_on = 0;
  int coil_blow_off = 1;
  int coil_open = 2;
  int coil_close = 3;
  int input_vacuum_ok = 0;
  int input_part_present = 1;
  int input_open_reached = 2;
  int input_closed_reached = 3;
  int register_vacuum_mbar = 0;  // input register, vacuum level in mbar below ambient
  double vacuum_ok_mbar = 600;
  double cup_diameter_mm = 8.0;
  double cup_max_tilt_deg = 30.0;
  // The tool body behind the cup: a cylinder of this radius along -z_tool for tool_length_mm. The
  // pick planner keeps it clear of pellets and walls; the simulated world nudges what it hits.
  double tool_radius_mm = 4.0;   // config/sim-cell.yaml: a straight suction tube as wide as the cup
  double tool_length_mm = 80.0;
  // Tube-mouth light barriers (docs/gripper-io.md): one discrete input per tube, in tube order,
  // 1 = beam interrupted. Empty: not wired (a release counts as inserted when the part leaves).
  std::vector<int> input_tube_mouth;
  // Coupler watchdog (hal/gripper_io): written on connect so outputs fall to the coupler's safe
  // state when the controller goes silent. -1 / 0: not programmed (outputs keep their last state).
  int watchdog_register = -1;     // holding register, WAGO 750: 0x1000
  double watchdog_time_ms = 0;
  double watchdog_unit_ms = 100;  // time per register count
  // The suction cup's centre on the flange; its z axis points out of the cup towards the part.
  // RSI poses (RIst, RKorr, home, rsi_start) are flange poses (the controller runs RSI in tool 0).
  KukaFrame T_flange_tcp;
};

struct CameraSpec {
  bool enabled = false;
  int width_px = 1280, height_px = 1024;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  KukaFrame T_base_camera;
  // Where frames come from (hal/camera, docs/camera.md): "sim" (pelletcell-sim's camera stream
  // at address:port), "replay" (PGM/PNG files in replay_dir), "aravis" (GigE Vision; needs Aravis).
  std::string driver = "sim";
  std::string address = "127.0.0.1";
  std::uint16_t port = 32002;
  std::string replay_dir;          // replay: a directory of .pgm/.png frames, taken in name order
  double exposure_us = 2000;       // the sim renders brightness proportional to it
  double frame_rate_hz = 5;        // sim stream rate while a client streams
  double timeout_ms = 2000;        // connect + one grab
};

struct ClassificationSpec {
  double standing_max_tilt_deg = 15;
  double lying_min_tilt_deg = 75;
};

// How the daemon runs the cell: scan, pick, transfer and recovery policy (docs/config.md).
struct PickingPolicy {
  double scan_speed_mm_s = 100;          // TCP speed during the scanning sweep
  double approach_distance_mm = 30;      // pre-pick pose this far out along the approach
  double approach_speed_mm_s = 50;       // descend to the part and lift off, along the approach
  double transfer_height_mm = 300;       // cup z for moves between the bin and the tubes
  double tube_release_height_mm = 5;     // the cup releases this far above the tube mouth
  // After the part left the cup, the tube's mouth beam must see it pass within this (else the
  // tube is marked jammed and the pellet counted lost at the tube).
  double tube_pass_timeout_ms = 500;
  double vacuum_timeout_ms = 400;        // vacuum-ok must come within this after vacuum on
  int max_attempts = 3;                  // per pellet and scan; never twice on the same point
  double retry_shift_mm = 1.5;           // each retry moves the pick point this far along the face
  int max_recovery_scans = 2;            // nothing pickable: rescans before asking the operator
  int max_picks_per_scan = 0;            // 0: the whole batch
  // The sweeps that make one scan, merged into one cloud (core/motion/bin_sweep.h passes: 0 straight
  // down, 1 and 2 tilted +-15 deg). Recovery scans use the passes not in this list.
  std::vector<int> scan_passes{0};
  // End the bin without the scan that would only show it empty, when the last batch's scan proves
  // the batch is all the bin holds and every pick of it went cleanly (docs/cell-controller.md).
  bool infer_empty = false;
  // After a batch that went cleanly, pick the wall-blocked pellets of the same scan that no batch
  // pick came near with the cup turned on their mantle (core/cell/recovery.cpp), instead of only
  // after a rescan that found nothing else pickable.
  bool turned_after_batch = false;
  // The planner may put the cup on the mantle turned about the pellet axis (up to 60 deg, the
  // normal within the cup's tilt) when a neighbour or a wall blocks the top line's tool path.
  bool turned_in_plan = false;
};

// The daemon process (overridable on its command line; systemd sets the directories).
struct DaemonSpec {
  std::string state_dir = "/var/lib/pelletcell";
  std::string socket_path = "/run/pelletcell/pelletcelld.sock";
  std::string socket_group = "pelletcell";  // may connect to the socket; empty: the daemon's group
  std::string log_level = "info";           // trace debug info warn error critical off
};

struct CellConfig {
  std::string source_path;  // the file it came from, for messages
  PelletSpec pellet;
  BinSpec bin;
  TubeRackSpec tubes;
  ScannerSpec scanner;
  RobotSpec robot;
  GripperIoMap gripper;
  CameraSpec camera;
  ClassificationSpec classification;
  PickingPolicy picking;
  DaemonSpec daemon;
};

}  // namespace pelletcell
