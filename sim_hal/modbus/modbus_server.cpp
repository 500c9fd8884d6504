// The serving loop: poll() over the listener and every client with a short timeout (so stop()
// is prompt), one libmodbus context whose socket is switched per client, the mapping guarded by
// a mutex because the test or the simulated cell changes inputs from other threads.
#include "sim_hal/modbus/modbus_server.h"

#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

#include "core/common/error.h"

namespace pelletcell::sim {
namespace {

constexpr int kPollTimeoutMs = 5;
constexpr int kByteTimeoutUs = 20000;

int grown(int count, std::initializer_list<int> addresses) {
  for (int a : addresses) count = std::max(count, a + 1);
  return count;
}

}  // namespace

struct ModbusGripperServer::Impl {
  ModbusServerSettings settings;
  GripperWorld world;
  modbus_mapping_t* mapping = nullptr;
  modbus_t* ctx = nullptr;
  int listener = -1;
  std::vector<int> client_fds;  // serving thread only
  std::atomic<std::size_t> client_count{0};
  std::uint16_t bound_port = 0;
  std::thread thread;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> requests{0};
  mutable std::mutex mutex;  // mapping, world, changes
  std::vector<CoilWrite> changes;
  std::chrono::steady_clock::time_point last_request = std::chrono::steady_clock::now();
  bool watchdog_expired = false;
  std::atomic<std::uint64_t> watchdog_expiries{0};

  explicit Impl(ModbusServerSettings s) : settings(std::move(s)), world(settings.world_settings) {
    const GripperIoMap& m = settings.map;
    settings.coils = grown(settings.coils, {m.coil_vacuum_on, m.coil_blow_off, m.coil_open, m.coil_close});
    settings.discrete_inputs = grown(settings.discrete_inputs,
        {m.input_vacuum_ok, m.input_part_present, m.input_open_reached, m.input_closed_reached});
    for (int a : m.input_tube_mouth) settings.discrete_inputs = std::max(settings.discrete_inputs, a + 1);
    settings.input_registers = grown(settings.input_registers, {m.register_vacuum_mbar});
    settings.holding_registers = grown(settings.holding_registers, {settings.watchdog_register});
    mapping = modbus_mapping_new(settings.coils, settings.discrete_inputs,
                                 settings.holding_registers, settings.input_registers);
    if (mapping == nullptr) throw DeviceError("sim Modbus server: cannot allocate the register map");
    write_world_inputs();
  }

  ~Impl() { modbus_mapping_free(mapping); }

  bool coil_at(int address) const {
    return address >= 0 && address < mapping->nb_bits && mapping->tab_bits[address] != 0;
  }

  void write_world_inputs() {
    if (!settings.world) return;
    const GripperInputs in = world.inputs();
    const GripperIoMap& m = settings.map;
    auto set_bit = [&](int address, bool value) {
      if (address >= 0 && address < mapping->nb_input_bits) mapping->tab_input_bits[address] = value;
    };
    set_bit(m.input_vacuum_ok, in.vacuum_ok);
    set_bit(m.input_part_present, in.part_present);
    set_bit(m.input_open_reached, in.open_reached);
    set_bit(m.input_closed_reached, in.closed_reached);
    if (m.register_vacuum_mbar >= 0 && m.register_vacuum_mbar < mapping->nb_input_registers) {
      mapping->tab_input_registers[m.register_vacuum_mbar] =
          static_cast<std::uint16_t>(std::clamp(in.vacuum_mbar, 0.0, 65535.0) + 0.5);
    }
  }

  void step_world(double dt_ms) {
    if (!settings.world) return;
    const GripperIoMap& m = settings.map;
    GripperOutputs out;
    out.vacuum_on = coil_at(m.coil_vacuum_on);
    out.blow_off = coil_at(m.coil_blow_off);
    out.open = coil_at(m.coil_open);
    out.close = coil_at(m.coil_close);
    world.step(out, dt_ms);
    write_world_inputs();
  }

  void check_watchdog(std::chrono::steady_clock::time_point now) {
    const int wd = settings.watchdog_register;
    if (wd < 0 || mapping->tab_registers[wd] == 0 || watchdog_expired) return;
    const double silent_ms = std::chrono::duration<double, std::milli>(now - last_request).count();
    if (silent_ms <= mapping->tab_registers[wd] * settings.watchdog_unit_ms) return;
    std::fill(mapping->tab_bits, mapping->tab_bits + mapping->nb_bits, 0);
    watchdog_expired = true;
    ++watchdog_expiries;
  }

  void listen() {
    ctx = modbus_new_tcp(settings.address.c_str(), bound_port != 0 ? bound_port : settings.port);
    if (ctx == nullptr) throw DeviceError("sim Modbus server: bad address '" + settings.address + "'");
    // poll() said the frame has started; a client that stops mid-frame (or sends garbage with a
    // long length) must not stall the others for libmodbus's default 500 ms byte timeout.
    modbus_set_byte_timeout(ctx, 0, kByteTimeoutUs);
    // On a malformed request modbus_reply sleeps the response timeout before flushing the
    // socket; keep that short too.
    modbus_set_response_timeout(ctx, 0, kByteTimeoutUs);
    listener = modbus_tcp_listen(ctx, 8);
    if (listener == -1) {
      const int err = errno;
      modbus_free(ctx);
      ctx = nullptr;
      throw DeviceError("sim Modbus server: cannot listen on " + settings.address + ":" +
                        std::to_string(bound_port != 0 ? bound_port : settings.port) + ": " +
                        std::strerror(err));
    }
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
    bound_port = ntohs(addr.sin_port);
  }

  void serve() {
    auto last = std::chrono::steady_clock::now();
    std::vector<pollfd> fds;
    std::vector<std::uint8_t> query(MODBUS_TCP_MAX_ADU_LENGTH);
    while (!stop) {
      fds.assign(1, pollfd{listener, POLLIN, 0});
      for (int fd : client_fds) fds.push_back(pollfd{fd, POLLIN, 0});
      const int ready = ::poll(fds.data(), fds.size(), kPollTimeoutMs);
      const auto now = std::chrono::steady_clock::now();
      {
        std::lock_guard lock(mutex);
        step_world(std::chrono::duration<double, std::milli>(now - last).count());
        check_watchdog(now);
      }
      last = now;
      if (ready <= 0) continue;
      if (fds[0].revents & POLLIN) accept_client();
      for (std::size_t i = 1; i < fds.size(); ++i) {
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) serve_client(fds[i].fd, query);
      }
      client_count = client_fds.size();
    }
  }

  void accept_client() {
    const int fd = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd >= 0) client_fds.push_back(fd);
  }

  void serve_client(int fd, std::vector<std::uint8_t>& query) {
    modbus_set_socket(ctx, fd);
    const int length = modbus_receive(ctx, query.data());
    if (length == -1) {  // closed by the client or unreadable: forget it
      ::close(fd);
      client_fds.erase(std::remove(client_fds.begin(), client_fds.end(), fd), client_fds.end());
      return;
    }
    if (length == 0) return;
    std::lock_guard lock(mutex);
    last_request = std::chrono::steady_clock::now();
    watchdog_expired = false;
    const int unit = query[modbus_get_header_length(ctx) - 1];
    if (unit != settings.unit_id) {
      // What a gateway answers for a unit it does not have.
      modbus_reply_exception(ctx, query.data(), MODBUS_EXCEPTION_GATEWAY_TARGET);
    } else {
      std::vector<std::uint8_t> before(mapping->tab_bits, mapping->tab_bits + mapping->nb_bits);
      modbus_reply(ctx, query.data(), length, mapping);
      for (int a = 0; a < mapping->nb_bits; ++a) {
        if (before[a] != mapping->tab_bits[a]) changes.push_back({a, mapping->tab_bits[a] != 0});
      }
    }
    ++requests;
  }

  void close_all() {
    for (int fd : client_fds) ::close(fd);
    client_fds.clear();
    client_count = 0;
    if (listener >= 0) ::close(listener);
    listener = -1;
    if (ctx != nullptr) modbus_free(ctx);
    ctx = nullptr;
  }
};

ModbusGripperServer::ModbusGripperServer(ModbusServerSettings settings)
    : impl_(std::make_unique<Impl>(std::move(settings))) {}

ModbusGripperServer::~ModbusGripperServer() { stop(); }

void ModbusGripperServer::start() {
  if (impl_->thread.joinable()) return;
  impl_->listen();
  impl_->stop = false;
  impl_->thread = std::thread([this] { impl_->serve(); });
}

void ModbusGripperServer::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->stop = true;
  impl_->thread.join();
  impl_->close_all();
}

bool ModbusGripperServer::running() const { return impl_->thread.joinable(); }
std::uint16_t ModbusGripperServer::port() const { return impl_->bound_port; }

void ModbusGripperServer::set_sealed(bool sealed) {
  std::lock_guard lock(impl_->mutex);
  impl_->world.set_sealed(sealed);
  impl_->write_world_inputs();
}

bool ModbusGripperServer::coil(int address) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->coil_at(address);
}

void ModbusGripperServer::set_discrete_input(int address, bool value) {
  std::lock_guard lock(impl_->mutex);
  if (address < 0 || address >= impl_->mapping->nb_input_bits) {
    throw Error("sim Modbus server: no discrete input " + std::to_string(address));
  }
  impl_->mapping->tab_input_bits[address] = value;
}

void ModbusGripperServer::set_input_register(int address, std::uint16_t value) {
  std::lock_guard lock(impl_->mutex);
  if (address < 0 || address >= impl_->mapping->nb_input_registers) {
    throw Error("sim Modbus server: no input register " + std::to_string(address));
  }
  impl_->mapping->tab_input_registers[address] = value;
}

bool ModbusGripperServer::discrete_input(int address) const {
  std::lock_guard lock(impl_->mutex);
  return address >= 0 && address < impl_->mapping->nb_input_bits &&
         impl_->mapping->tab_input_bits[address] != 0;
}

std::uint16_t ModbusGripperServer::input_register(int address) const {
  std::lock_guard lock(impl_->mutex);
  if (address < 0 || address >= impl_->mapping->nb_input_registers) return 0;
  return impl_->mapping->tab_input_registers[address];
}

std::uint16_t ModbusGripperServer::holding_register(int address) const {
  std::lock_guard lock(impl_->mutex);
  if (address < 0 || address >= impl_->mapping->nb_registers) return 0;
  return impl_->mapping->tab_registers[address];
}

std::uint64_t ModbusGripperServer::watchdog_expiries() const { return impl_->watchdog_expiries; }

std::vector<CoilWrite> ModbusGripperServer::coil_changes() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->changes;
}

std::uint64_t ModbusGripperServer::requests() const { return impl_->requests; }
std::size_t ModbusGripperServer::clients() const { return impl_->client_count; }

}  // namespace pelletcell::sim
