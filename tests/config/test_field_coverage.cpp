// Tripwire: the loader reads every field of CellConfig. Each mirror below lists the fields that
// config_loader.cpp reads, in declaration order; when someone adds a field to cell_config.h the
// sizes part and this test says where to add it (config_loader.cpp, sim-cell.yaml,
// docs/config.md). A field small enough to hide in padding escapes it, so it is a net, not proof.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;

namespace mirror {
struct Frame {
  double x, y, z, a, b, c;
};
struct Workspace {
  double x_min, y_min, z_min, x_max, y_max, z_max;
};
struct Pellet {
  double diameter, length;
};
struct Bin {
  double x_min, y_min, x_max, y_max, floor_z, wall_height, floor_removal;
};
struct Tubes {
  std::vector<Eigen::Vector3d> mouths;
  double inner_diameter;
  int capacity;
};
struct LltContainer {
  std::vector<std::string> fields;
  bool little_endian;
  int profiles_per_container;
};
struct LltRegisters {
  std::uint64_t exposure, idle, trigger, laser_power, rearrangement, heartbeat_timeout;
};
struct Llt {
  std::string expected_vendor, transfer_mode;
  int reflection;
  std::string transmission_feature, transmission_value;
  std::int64_t trigger_value, laser_power_value, rearrangement_value;
  LltContainerSpec container;
  int packet_size, heartbeat_timeout_ms;
  double stream_timeout_ms;
  int aravis_buffers, pool_buffers;
  LltRegistersSpec registers;
};
struct Scanner {
  std::string model;
  int points;
  double rate, exposure, z_min, z_max, fan;
  Eigen::Vector3d detector;
  double incidence, noise, outliers, drift, offset;
  KukaFrame mount;
  double deviation;
  std::string driver, address;
  std::uint16_t port;
  double time_offset;
  LltSpec llt;
};
struct Telegram {
  std::string rob_root, sen_root, actual_pose, setpoint_pose, actual_axes, setpoint_axes, external_axes,
      delay, ipoc, cart_correction, axis_correction, stop, message;
  std::vector<std::string> digital_inputs;
};
struct Robot {
  std::string address;
  std::uint16_t port;
  std::string sentype;
  int cycle, link_lost, timeout;
  bool absolute, standby;
  int cpu, standby_cpu, spin, standby_after;
  double speed, accel, jerk, angular_speed, angular_accel, angular_jerk, step, correction,
      correction_angle;
  WorkspaceBox workspace;
  KukaFrame home, start;
  Telegram telegram;
};
struct Gripper {
  std::string address;
  std::uint16_t port;
  int unit;
  double timeout;
  std::string tool;
  int coils[4], inputs[4], vacuum_register;
  double vacuum_ok, cup, tilt, tool_radius, tool_length;
  std::vector<int> tube_mouth;
  int watchdog_register;
  double watchdog_time, watchdog_unit;
  KukaFrame tcp;
};
struct Camera {
  bool enabled;
  int width, height;
  double fx, fy, cx, cy;
  KukaFrame pose;
  std::string driver, address;
  std::uint16_t port;
  std::string replay_dir;
  double exposure, rate, timeout;
};
struct Classification {
  double standing, lying;
};
struct Picking {
  double scan_speed, approach_distance, approach_speed, transfer_height, release_height,
      pass_timeout, vacuum_timeout;
  int attempts;
  double retry_shift;
  int recovery_scans, picks_per_scan;
  std::vector<int> scan_passes;
  bool infer_empty;
  bool turned_after_batch;
  bool turned_in_plan;
};
struct Daemon {
  std::string state_dir, socket, group, log_level;
};
struct Cell {
  std::string source;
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
}  // namespace mirror

#define PELLETCELL_EXPECT_FIELDS(Real, Mirror)                                   \
  do {                                                                           \
    INFO(#Real                                                                   \
         " changed in cell_config.h: read the new field in config_loader.cpp, "  \
         "add it to config/sim-cell.yaml and docs/config.md, then to " #Mirror); \
    CHECK(sizeof(Real) == sizeof(Mirror));                                       \
  } while (false)

TEST_CASE("the loader covers every field of CellConfig", "[config]") {
  PELLETCELL_EXPECT_FIELDS(PelletSpec, mirror::Pellet);
  PELLETCELL_EXPECT_FIELDS(BinSpec, mirror::Bin);
  PELLETCELL_EXPECT_FIELDS(TubeRackSpec, mirror::Tubes);
  PELLETCELL_EXPECT_FIELDS(ScannerSpec, mirror::Scanner);
  PELLETCELL_EXPECT_FIELDS(LltSpec, mirror::Llt);
  PELLETCELL_EXPECT_FIELDS(LltContainerSpec, mirror::LltContainer);
  PELLETCELL_EXPECT_FIELDS(LltRegistersSpec, mirror::LltRegisters);
  PELLETCELL_EXPECT_FIELDS(KukaFrame, mirror::Frame);
  PELLETCELL_EXPECT_FIELDS(WorkspaceBox, mirror::Workspace);
  PELLETCELL_EXPECT_FIELDS(RsiTelegramSpec, mirror::Telegram);
  PELLETCELL_EXPECT_FIELDS(RobotSpec, mirror::Robot);
  PELLETCELL_EXPECT_FIELDS(GripperIoMap, mirror::Gripper);
  PELLETCELL_EXPECT_FIELDS(CameraSpec, mirror::Camera);
  PELLETCELL_EXPECT_FIELDS(ClassificationSpec, mirror::Classification);
  PELLETCELL_EXPECT_FIELDS(PickingPolicy, mirror::Picking);
  PELLETCELL_EXPECT_FIELDS(DaemonSpec, mirror::Daemon);
  PELLETCELL_EXPECT_FIELDS(CellConfig, mirror::Cell);
}
